#include "protocols/scene.hpp"

#include "models/model_spec.hpp"
#include "protocols/protocol.hpp"
#include "solvers/explicit_solver.hpp"
#include "solvers/quasistatic_solver.hpp"
#include "solvers/solver_keys.hpp"
#include "src/scene/scene_keys.hpp"
#include "src/scene/scene_loader.hpp"

namespace tangle {
namespace {

/// The options of the scene's solution path, each problem named with its place in the scene.
void check_solver_options(const SceneSpec& scene, const Protocol& protocol) {
  const ValueTable& solver = *scene.table("solver");
  std::vector<OptionProblem> problems;
  if (solver.text("kind") == "quasistatic") {
    const std::optional<LoadParameter> load = protocol.load(scene);
    if (!load)
      throw scene.error("solver.kind", "the quasi-static path steps a protocol's load parameter: the scene needs a "
                                       "protocol such as [pair_test]");
    problems = quasistatic_options(solver, load->length).problems();
  } else {
    problems = explicit_options(solver).problems();
  }
  SceneProblems report;
  for (const OptionProblem& p : problems) report.add(scene, p.key, p.what, p.unit, p.value);
  report.throw_if_any();
}

/// The scene with its protocol's particles and groups, every input check made.
SceneSpec completed(SceneSpec scene) {
  const Protocol& protocol = protocol_of(scene);
  protocol.place(scene);
  model_spec(scene);
  check_solver_options(scene, protocol);
  return scene;
}

}  // namespace

const schema::Schema& scene_schema() {
  static const schema::Schema s = [] {
    schema::Schema all;
    add_scene_keys(all);
    add_model_keys(all);
    add_solver_keys(all);
    for (const Protocol* p : protocols()) p->add_keys(all);
    return all;
  }();
  return s;
}

SceneSpec load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  return completed(parse_scene_file(path, scene_schema(), overrides));
}

SceneSpec load_scene_text(const std::string& text, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
  return completed(parse_scene_text(text, source_name, scene_schema(), overrides));
}

}  // namespace tangle
