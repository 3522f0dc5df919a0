#include "protocols/run.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "models/boundary_term.hpp"
#include "models/contact_normal.hpp"
#include "models/model_spec.hpp"
#include "models/sphere_contact.hpp"
#include "protocols/protocol.hpp"
#include "protocols/run_setup.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/plot.hpp"

namespace tangle {
namespace {

/// The model of the scene, with the neighbour skin of its [solver].
ModelSpec model_of(const SceneSpec& scene) {
  ModelSpec spec = model_spec(scene);
  spec.skin = scene.table("solver")->number("skin");
  return spec;
}

bool quasistatic_path(const SceneSpec& scene) { return scene.table("solver")->text("kind") == "quasistatic"; }

/// The quasi-static path's drive: each group moves by (its velocity / the load rate) lambda.
std::vector<DrivenGroup> driven_groups(const SceneSpec& scene, const BuiltScene& built, const LoadParameter& load) {
  std::vector<DrivenGroup> groups;
  for (const GroupSpec& g : scene.groups)
    groups.push_back({g.name, built.groups.at(g.name),
                      g.motion == GroupSpec::Motion::Velocity ? Vec3(g.velocity / load.rate) : Vec3::Zero()});
  return groups;
}

/// The quasi-static path's boundary drives: the protocol's, found in the model by name.
std::vector<DrivenBoundary> driven_boundaries(const SceneSpec& scene, const Protocol& protocol, const Model& model) {
  std::vector<DrivenBoundary> driven;
  const BoundaryTerm* term = model.boundary_contacts();
  for (const auto& [name, rate] : protocol.driven_boundaries(scene)) {
    std::size_t k = 0;
    while (term && k < term->boundaries().size() && term->boundaries()[k]->name() != name) ++k;
    TANGLE_CHECK(term && k < term->boundaries().size(), "the protocol drives a boundary '" + name + "' the model lacks");
    driven.push_back({name, k, rate});
  }
  return driven;
}

std::vector<PrescribedGroup> prescribed_groups(const SceneSpec& scene, const BuiltScene& built) {
  std::vector<PrescribedGroup> groups;
  for (const GroupSpec& g : scene.groups)
    groups.push_back({g.name, built.groups.at(g.name),
                      Motion{g.motion == GroupSpec::Motion::Velocity ? g.velocity : Vec3::Zero(), g.ramp_time}});
  return groups;
}

/// Refuses, before anything is built, a scene whose spheres would exceed solver.max_spheres
/// (counted from the backbones' lengths and spacings), naming the spacing of the largest shape.
void check_sphere_count(const SceneSpec& scene) {
  std::map<std::string, double> per_shape;
  for (const auto& [name, shape] : scene.shapes) {
    const std::vector<Vec3> backbone = backbone_polyline(shape);
    double spheres = 1;
    for (std::size_t i = 1; i < backbone.size(); ++i)
      spheres += std::ceil((backbone[i] - backbone[i - 1]).norm() / shape.spacing);
    per_shape[name] = spheres;
  }
  double total = 0, largest = 0;
  std::string largest_shape;
  for (const PlacementSpec& p : scene.particles) {
    total += per_shape.at(p.shape);
    if (per_shape.at(p.shape) > largest) largest = per_shape.at(p.shape), largest_shape = p.shape;
  }
  const double limit = static_cast<double>(scene.table("solver")->integer("max_spheres"));
  if (total > limit)
    throw scene.error("shapes." + largest_shape + ".spacing",
                      format("the scene would build %.3g spheres (%.3g per '%s'), more than solver.max_spheres = %.0f: "
                             "coarsen the spacing, place fewer particles or raise solver.max_spheres",
                             total, largest, largest_shape.c_str(), limit),
                      "m", number_text(scene.shapes.at(largest_shape).spacing));
}

/// What sets the explicit time step, named when a run would need too many.
constexpr const char* kTimeStepCauses =
    " s (solver.time_step, or solver.safety times the stable step of the stiffest bond or contact over the "
    "lightest sphere: the materials' young_modulus and density, the shapes' sphere_diameter and wire section, "
    "contact.normal_stiffness and tangential_ratio, and solver.mass_scale)";

/// Refuses a run that needs more than solver.max_steps steps of `step` (a time step [s], or
/// the smallest quasi-static increment over l) to cover the protocol's extent.
void check_step_count(const SceneSpec& scene, const RunExtent& extent, double step, bool quasistatic) {
  const double steps = (quasistatic ? extent.load : extent.time) / step;
  const double limit = scene.table("solver")->number("max_steps");
  if (!(steps <= limit))
    throw scene.error("solver.max_steps",
                      format("the run may need %.3g %s (%s = %.3g %s set by %s, in %s of %.3g%s), more than the limit",
                             steps, quasistatic ? "increments" : "time steps", quasistatic ? "load" : "time",
                             quasistatic ? extent.load : extent.time, quasistatic ? "l" : "s", extent.keys.c_str(),
                             quasistatic ? "smallest increments" : "steps", step,
                             quasistatic ? " l (solver.min_increment)" : kTimeStepCauses) +
                          ": change those keys or raise solver.max_steps",
                      "", number_text(limit));
}

/// The checks of the work a scene asks for that need nothing built: its sphere count and, on the
/// quasi-static path, its increments at the smallest size.
void check_work_before_building(const SceneSpec& scene, const Protocol& protocol) {
  check_sphere_count(scene);
  if (quasistatic_path(scene))
    check_step_count(scene, protocol.extent(scene), scene.table("solver")->number("min_increment"), true);
}

/// The scene key that placed particle p ("particles[3].position"), or "" for a particle the
/// protocol made.
std::string placement_key(const SceneSpec& scene, const System& system, int p) {
  const std::string& name = system.particles[p].name;
  for (const PlacementSpec& placement : scene.particles)
    if (placement.name == name && placement.key.rfind("particles[", 0) == 0) return placement.key + ".position";
  return "";
}

/// The scene keys that place a boundary of the scene ("walls[1].point, walls[1].normal"), or ""
/// for one the protocol made.
std::string boundary_keys(const SceneSpec& scene, const Boundary& boundary) {
  const bool wall = std::string(boundary.kind()) == "wall";
  for (const ValueTable& entry : scene.entries(wall ? "walls" : "rods"))
    if (entry.text("name") == boundary.name())
      return wall ? entry.key("point") + ", " + entry.key("normal")
                  : entry.key("x") + ", " + entry.key("y") + ", " + entry.key("radius");
  return "";
}

/// Refuses a starting geometry the run could not begin from, naming the particles and the
/// boundary: two particles overlapping by more than solver.max_overlap (the run would stop on
/// its first step), or a sphere whose centre lies on the far side of a wall or inside a rod
/// (the contact would push it further out, or through).
void check_initial_geometry(const SceneSpec& scene, const System& system, const Model& model) {
  const Spheres& s = system.spheres;
  const double limit = scene.table("solver")->number("max_overlap");
  if (const SphereContactTerm* contacts = model.sphere_contacts())
    for (const auto& [a, b] : contacts->pairs()) {
      const double d = 2 * std::min(s.radius[a], s.radius[b]);
      const double delta = sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]);
      if (!(delta > limit * d)) continue;
      const std::string key = placement_key(scene, system, std::max(s.particle[a], s.particle[b]));
      throw scene.error(key.empty() ? protocol_of(scene).section() : key,
                        format("at the start %s and %s overlap by %.3g m = %.3g d, more than solver.max_overlap = "
                               "%g d: move the particles apart",
                               model.sphere_name(a).c_str(), model.sphere_name(b).c_str(), delta, delta / d, limit));
    }
  if (const BoundaryTerm* boundaries = model.boundary_contacts())
    for (std::size_t c = 0; c < boundaries->candidate_count(); ++c) {
      const int i = boundaries->candidate_sphere(c);
      const Boundary& boundary = *boundaries->boundaries()[boundaries->candidate_boundary(c)];
      if (!boundary.active) continue;
      const double delta = boundary.overlap(s.x[i], s.radius[i]);
      const double d = 2 * s.radius[i];
      const bool through = delta >= s.radius[i];
      if (!through && !(delta > limit * d)) continue;
      const bool wall = std::string(boundary.kind()) == "wall";
      const std::string keys = boundary_keys(scene, boundary);
      const std::string where =
          std::string(boundary.kind()) + " '" + boundary.name() + "'" + (keys.empty() ? "" : " (" + keys + ")");
      const std::string what = !through ? "overlaps " + where + " by more than solver.max_overlap = " +
                                              number_text(limit) + " d"
                               : wall   ? "has its centre on the far side of " + where
                                        : "has its centre inside " + where;
      const std::string particle_key = placement_key(scene, system, s.particle[i]);
      const std::string place = !particle_key.empty() ? particle_key
                                : !keys.empty()       ? keys.substr(0, keys.find(','))
                                                      : protocol_of(scene).section();
      throw scene.error(place, format("at the start %s %s (overlap %.3g m = %.3g d): move the particle to the free "
                                      "side, or the %s",
                                      model.sphere_name(i).c_str(), what.c_str(), delta, delta / d, boundary.kind()));
    }
}

std::string joined_terms(const Model& model) {
  std::string terms;
  for (const std::string& t : model.term_names()) terms += (terms.empty() ? "" : ", ") + t;
  return (terms.empty() ? std::string("none") : terms) + (model.has_damping() ? " (+ normal contact damping)" : "");
}

}  // namespace

RunSetup::RunSetup(const SceneSpec& s, const std::string& dir, const RunStart& how)
    : scene(s),
      protocol(protocol_of(s)),
      load(protocol.load(s)),
      out_dir((prepare_output_folder(dir, how.folder), dir)),
      log(dir + "/run.log", true, how.folder == OutputFolder::Resume),
      wall_start(wall_seconds()),
      start(how) {
  log.info("tangle " TANGLE_VERSION ": scene '" + scene.name + "' from " + scene.source +
           (resuming() ? ", resumed from " + start.state : start.state.empty() ? "" : ", from the state " + start.state));
  if (!resuming()) write_file_atomically(path("scene.resolved.toml"), scene.resolved_toml);
  check_work_before_building(scene, protocol);
  built = build_run_system(scene);
  const System& sys = built.system;
  log.info("built " + std::to_string(sys.particles.size()) + " particles, " + std::to_string(sys.spheres.size()) +
           " spheres, " + std::to_string(sys.bonds.size()) + " bonds, " + std::to_string(sys.exclusions.size()) +
           " same-particle contact exclusions");
  const ValueTable& solver_keys = *scene.table("solver");
  const double mass_scale = solver_keys.number("mass_scale");
  if (mass_scale != 1) log.info("mass scaling: every mass and inertia x " + number_text(mass_scale));
  model = assemble_run_model(scene, built.system);
  if (start.state.empty()) check_initial_geometry(scene, built.system, *model);
  log.info("assembled terms: " + joined_terms(*model));

  if (quasistatic_path(scene)) {
    QuasiStaticOptions options = quasistatic_options(solver_keys, load->length);
    const ProblemScales scales = default_scales(built.system, *model);
    quasistatic = std::make_unique<QuasiStaticSolver>(built.system, *model, driven_groups(scene, built, *load),
                                                      options, scales, driven_boundaries(scene, protocol, *model));
    log.info(format("quasi-static path (%s): %d free dofs, increments u/l %.3g (%.3g..%.3g), tolerance %.3g of "
                    "F = %.4g N, L = %.4g m, skin %.3g m",
                    options.nonlinear == QuasiStaticOptions::Nonlinear::Kinsol ? "kinsol" : "newton",
                    quasistatic->mask().free_count(), options.increment, options.min_increment,
                    options.max_increment, options.tolerance, scales.force, scales.length,
                    model->skin()));
    if (quasistatic->increment_cap() < options.max_increment * load->length)
      log.info("increments capped at u/l = " + number_text(quasistatic->increment_cap() / load->length) +
               " (solver.max_increment = " + number_text(options.max_increment) +
               "): a driven sphere moves at most the neighbour skin per increment, so no contact is stepped over");
    return;
  }
  const ExplicitOptions options = explicit_options(solver_keys);
  solver = std::make_unique<ExplicitSolver>(built.system, *model, prescribed_groups(scene, built), options);
  check_step_count(scene, protocol.extent(scene), solver->time_step(), false);
  log.info(format("explicit path: dt = %.4g s (stable estimate %.4g s), skin %.3g m, local damping %.3g",
                  solver->time_step(), solver->stable_estimate(), model->skin(), options.local_damping));
}

void RunSetup::check_health(const std::string& where, double overlap) const {
  model->check_state(built.system.spheres);
  double d_min = HUGE_VAL;
  for (double r : built.system.spheres.radius) d_min = std::min(d_min, 2 * r);
  const double limit = scene.table("solver")->number("max_overlap");
  if (overlap > limit * d_min)
    throw InvariantError(format("contact overlap %.3g m = %.3g d exceeds solver.max_overlap = %g d", overlap,
                                overlap / d_min, limit) +
                         " at " + where + ": the contact is too soft for this force (raise contact.normal_stiffness)" +
                         (solver ? ", or the time step too large" : ""));
}

void RunSetup::plot(const std::string& csv, const std::string& png, const std::string& x, const std::string& y,
                    const std::string& title, const std::string& x_label, const std::string& y_label) {
  if (!scene.output.plots) return;
  draw_plot_logged({path(csv), path(png), x, {y}, title, x_label, y_label, false}, log);
}

int run_job(const SceneSpec& scene, const std::string& out_dir, const RunStart& start) {
  const Protocol& protocol = protocol_of(scene);
  if (!start.state.empty() && !protocol.starts_from_states())
    throw InputError("the " + (protocol.section().empty() ? std::string("run without a protocol")
                                                          : "[" + protocol.section() + "] protocol") +
                     " writes no checkpoints and cannot start from the state " + start.state);
  RunSetup run(scene, out_dir, start);
  return run.protocol.run(run);
}

BuiltScene build_run_system(const SceneSpec& scene) {
  BuiltScene built = build_scene(scene);
  const double mass_scale = scene.table("solver")->number("mass_scale");
  if (mass_scale != 1) scale_masses(built.system.spheres, mass_scale);
  return built;
}

std::unique_ptr<Model> assemble_run_model(const SceneSpec& scene, const System& system) {
  return std::make_unique<Model>(system, model_of(scene));
}

double explicit_time_step(const SceneSpec& scene, BuiltScene& built, Model& model) {
  return ExplicitSolver(built.system, model, prescribed_groups(scene, built), explicit_options(*scene.table("solver")))
      .time_step();
}

CheckedScene check_job(const SceneSpec& scene) {
  const Protocol& protocol = protocol_of(scene);
  check_work_before_building(scene, protocol);
  BuiltScene built = build_run_system(scene);
  const std::unique_ptr<Model> model = assemble_run_model(scene, built.system);
  check_initial_geometry(scene, built.system, *model);
  if (!quasistatic_path(scene))
    check_step_count(scene, protocol.extent(scene), explicit_time_step(scene, built, *model), false);
  CheckedScene c;
  c.particles = built.system.particles.size();
  c.spheres = built.system.spheres.size();
  c.bonds = built.system.bonds.size();
  c.exclusions = built.system.exclusions.size();
  c.terms = joined_terms(*model);
  return c;
}

}  // namespace tangle
