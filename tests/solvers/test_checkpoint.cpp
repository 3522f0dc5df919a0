// Checkpoints: a run written to a state file and read back into a freshly built run continues
// bit for bit as if it had never stopped (contacts, friction springs, moving boundaries and the
// solver's forces all carried over), and a state of another system is refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "protocols/scene.hpp"
#include "solvers/explicit_solver.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/io/state_file.hpp"
#include "tests/file_text.hpp"

namespace tangle {
namespace {

// Two staples lying flat, one on the floor (sunk 2 % of d) and one on it, shifted along the
// crown, under a strong gravity, with friction; the lower one pushed along x by a moving rod.
const char* kScene = R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850.0
[shapes.staple]
kind = "staple"
theta = 60.0
[[particles]]
shape = "staple"
position = [0.0, 0.0, 0.2205e-3]
rotation = [90.0, 0.0, 0.0]
[[particles]]
shape = "staple"
position = [-3e-3, 0.0, 0.6615e-3]
rotation = [90.0, 0.0, 0.0]
[contact]
friction = 0.3
restitution = 0.5
[gravity]
acceleration = [0.0, 0.0, -2000.0]
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[rods]]
name = "pusher"
x = 6.85e-3
y = 0.0
radius = 0.5e-3
[solver]
duration = 1.0
)";

struct SteppedRun {
  explicit SteppedRun(const SceneSpec& scene)
      : built(build_scene(scene)), model(built.system, model_spec(scene)),
        solver(built.system, model, {}, ExplicitOptions{}) {}
  BuiltScene built;
  Model model;
  ExplicitSolver solver;
};

std::string state_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tangle_checkpoint_" + name + ".state")).string();
}

void write(const SteppedRun& run, const std::string& path) {
  StateWriter out;
  write_spheres(out, run.built.system);
  run.model.write_state(out);
  run.solver.write_state(out);
  out.write(path);
}

void read(SteppedRun& run, const std::string& path) {
  StateReader in(path);
  read_spheres(in, run.built.system);
  run.model.read_state(in);
  run.solver.read_state(in);
  in.finish();
}

TEST(Checkpoint, ResumedRunContinuesBitForBit) {
  const SceneSpec scene = load_scene_text(kScene, "<checkpoint>");
  SteppedRun whole(scene);
  whole.solver.set_boundary_motion(1, Vec3(-0.5, 0, 0), 1e-5);  // boundaries: floor, pusher
  for (int k = 0; k < 1500; ++k) whole.solver.step();
  ASSERT_GT(whole.model.boundary_contacts()->reaction(1).norm(), 0) << "the rod must push at the checkpoint";
  ASSERT_GT(whole.solver.last_stats().active_contacts, 0) << "the staples must touch at the checkpoint";
  const std::string path = state_path("resume");
  write(whole, path);
  for (int k = 0; k < 1500; ++k) whole.solver.step();

  SteppedRun resumed(scene);
  read(resumed, path);
  for (int k = 0; k < 1500; ++k) resumed.solver.step();
  const Spheres &a = whole.built.system.spheres, &b = resumed.built.system.spheres;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << "sphere " << i;
    ASSERT_EQ(a.v[i], b.v[i]) << "sphere " << i;
    ASSERT_EQ(a.omega[i], b.omega[i]) << "sphere " << i;
    ASSERT_EQ(a.q[i].coeffs(), b.q[i].coeffs()) << "sphere " << i;
  }
  EXPECT_EQ(whole.solver.time(), resumed.solver.time());
  EXPECT_EQ(whole.solver.steps(), resumed.solver.steps());
  EXPECT_EQ(whole.model.boundary_contacts()->reaction(1), resumed.model.boundary_contacts()->reaction(1));
  EXPECT_EQ(whole.model.boundary_contacts()->boundaries()[1]->position(),
            resumed.model.boundary_contacts()->boundaries()[1]->position());
}

TEST(Checkpoint, StateOfAnotherSystemOrCutShortIsRefused) {
  const SceneSpec scene = load_scene_text(kScene, "<checkpoint>");
  SteppedRun run(scene);
  const std::string path = state_path("other");
  write(run, path);
  const SceneSpec other = load_scene_text(kScene, "<checkpoint>", {"shapes.staple.theta=50.0"});
  SteppedRun different(other);
  try {
    read(different, path);
    FAIL() << "a state of another system was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another system"), std::string::npos) << e.what();
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  SteppedRun same(scene);
  EXPECT_THROW(read(same, path), InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(StateReader{path}, InputError);
}

// A damaged state that gives the floor (a plane) a size is refused, naming the file.
TEST(Checkpoint, StateGivingAWallASizeIsRefused) {
  const SceneSpec scene = load_scene_text(kScene, "<checkpoint>");
  SteppedRun run(scene);
  const std::string path = state_path("wall_size");
  write(run, path);
  std::string bytes = test::read_text(path);
  // In the boundary section, after the floor's name: its position (3 doubles), then its size.
  const std::size_t name = bytes.find("floor", bytes.find("boundary contacts"));
  ASSERT_NE(name, std::string::npos);
  const std::size_t size_at = name + 5 + 3 * sizeof(double);
  double size = -1;
  std::memcpy(&size, bytes.data() + size_at, sizeof size);
  ASSERT_EQ(size, 0.0) << "the state layout is not the one this test edits";
  size = 1e-3;
  std::memcpy(bytes.data() + size_at, &size, sizeof size);
  std::ofstream(path, std::ios::binary) << bytes;
  SteppedRun same(scene);
  try {
    read(same, path);
    FAIL() << "the floor was given a size";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("wall 'floor' has no size"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace tangle
