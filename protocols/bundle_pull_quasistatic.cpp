// The bundle pull on the quasi-static path (docs/design.md §4.3, §6.1): a clawed pile saved by
// the explicit stages is read (positions, rotations, contact and friction history; velocities
// are dropped), balanced where it was saved (the handoff: how far that first solve moves a
// sphere says how near equilibrium the saved pile was), its side walls removed and balanced
// again, then pulled in increments of the claws' separation, each a frictional equilibrium
// under gravity, until the bundle fails. Neither mass nor loading rate enters. Without a pile
// state, the explicit stages first pour and claw one in OUT/pile.
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "protocols/bundle_pile.hpp"
#include "protocols/bundle_test.hpp"
#include "protocols/run_setup.hpp"
#include "protocols/scene.hpp"
#include "protocols/solution_path.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"
#include "src/io/stop_request.hpp"

namespace tangle {
namespace {

/// The handoff may move a sphere at most this many diameters: further, the saved pile was not
/// settled (or was disturbed), and a strength pulled from it would not be the explicit pile's.
constexpr double kHandoffMotion = 0.5;

class QuasiStaticBundlePull {
 public:
  QuasiStaticBundlePull(RunSetup& run, const BundleSpec& spec);
  int execute();

 private:
  /// Pours and claws the scene's pile on the explicit path in OUT/pile; returns the exit code.
  int make_pile();
  void read_pile();
  /// The largest motion of a sphere in a balance [m], and that sphere.
  struct Motion {
    double largest = 0;
    std::size_t sphere = 0;
  };
  /// Balances the state as it is.
  Motion balance();
  /// The speed of the fastest sphere of the particle that owns `sphere` [m/s].
  double particle_speed(std::size_t sphere, const std::vector<Vec3>& v) const;
  void hand_over();
  /// The increments to failure or the largest strain; returns the exit code.
  int pull();
  /// Records the last equilibrium as a row; returns whether the pull ends there.
  bool add_row();
  void finish();
  double claw_force(const std::vector<std::size_t>& claw) const;

  RunSetup& run_;
  const BundleSpec& b_;
  QuasiStaticSolver& qs_;
  System& sys_;
  const BundleScales sc_;
  BundleBoundaries roles_;
  BundleOutputs out_;
  BundleProgress p_;
  std::unique_ptr<SolutionPath> path_;
  std::unique_ptr<CsvTable> force_, states_;
  double handoff_motion_ = 0, walls_off_motion_ = 0;
};

QuasiStaticBundlePull::QuasiStaticBundlePull(RunSetup& run, const BundleSpec& spec)
    : run_(run),
      b_(spec),
      qs_(*run.quasistatic),
      sys_(run.built.system),
      sc_(run.scene, spec),
      roles_(*run.model->boundary_contacts()),
      out_(run, spec, roles_, sc_) {}

int QuasiStaticBundlePull::execute() {
  if (run_.start.state.empty() && !run_.resuming()) {
    if (const int code = make_pile(); code != 0 || b_.until_clawed) return code;
    run_.start.state = run_.path("pile/clawed.state");
  }
  const StopSignalScope catch_stop;
  read_pile();
  try {
    hand_over();
  } catch (const StopRequested& e) {
    run_.log.info(std::string(e.what()) + " while balancing the pile state; nothing pulled yet");
    return kExitInterrupted;
  }
  path_ = make_solution_path(run_, 0);
  std::vector<std::string> columns = bundle_force_columns();
  for (const std::string& c : path_->series_columns()) columns.push_back(c);
  force_ = std::make_unique<CsvTable>(run_.path("bundle_force.csv"), columns, CsvWrite::Streamed);
  run_.log.info(format("pull: claws moving apart along x, %s, up to strain %g", path_->start_text().c_str(),
                       b_.max_strain));
  const int code = pull();
  if (code == 0) finish();
  return code;
}

int QuasiStaticBundlePull::pull() {
  const double start = wall_seconds();
  Progress progress(run_.log, "bundle pull", b_.max_strain, 2.0, Progress::Total::UpperBound);
  try {
    bool done = add_row();
    while (!done) {
      throw_if_stop_requested("between increments");
      path_->advance();
      done = add_row();
      p_.wall[2] = wall_seconds() - start;
      progress.update(qs_.load() / b_.claw_separation,
                      format("peak %.4g N, increment %ld", p_.watch.peak, qs_.increments()));
    }
  } catch (const StopRequested& e) {
    path_->flush();
    run_.log.info(std::string(e.what()) + format(" at strain %.4g; the force series so far is in %s (a quasi-static "
                                                 "pull writes no checkpoints: pull the pile state again with --from)",
                                                 qs_.load() / b_.claw_separation,
                                                 run_.path("bundle_force.csv").c_str()));
    return kExitInterrupted;
  } catch (...) {
    path_->flush();
    run_.log.info("stopped: the force series up to the failure is in " + run_.path("bundle_force.csv"));
    throw;
  }
  p_.wall[2] = wall_seconds() - start;
  path_->flush();
  return 0;
}

/// The scene as its resolved TOML without the [solver] keys that only the quasi-static path
/// takes, so that it loads with solver.kind = "explicit".
std::string explicit_scene_text(const SceneSpec& scene) {
  const schema::Schema& keys = scene_schema();
  std::istringstream in(scene.resolved_toml);
  std::string text, section;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '[') section = line;
    const std::size_t eq = line.find(" = ");
    if (section == "[solver]" && eq != std::string::npos) {
      const schema::Key* key = keys.find_key("solver", line.substr(0, eq));
      if (key && key->when_key == "kind" &&
          std::find(key->when_values.begin(), key->when_values.end(), "explicit") == key->when_values.end())
        continue;
    }
    text += line + "\n";
  }
  return text;
}

int QuasiStaticBundlePull::make_pile() {
  const std::string dir = run_.path("pile");
  run_.log.info("no pile state given: the explicit stages pour the pile and lower the claws in " + dir +
                " (solver.kind = \"explicit\", bundle_test.until = \"clawed\"; its own run.log)");
  const SceneSpec pile =
      load_scene_text(explicit_scene_text(run_.scene), run_.scene.source, {"solver.kind=explicit", "bundle_test.until=clawed"});
  const int code = run_job(pile, dir);
  if (code != 0)
    run_.log.warn(format("the pile's explicit stages ended with exit code %d: see %s/run.log", code, dir.c_str()));
  return code;
}

void QuasiStaticBundlePull::read_pile() {
  if (run_.resuming())
    throw InputError("a quasi-static bundle pull writes no checkpoints and cannot be resumed: pull its pile state "
                     "again with --from");
  p_ = read_clawed_pile_state(run_.start.state, sys_, *run_.model, "the quasi-static path");
  for (auto& boundary : run_.model->boundary_contacts()->boundaries()) boundary->velocity = Vec3::Zero();
  states_ = std::make_unique<CsvTable>(run_.path(kBundleStatesTable), std::vector<std::string>{"stage", "strain",
                                                                                               "time_s", "file"},
                                       CsvWrite::Streamed);
  p_.restart_outputs();
  p_.stage = BundleStage::Pull;
  p_.watch = b_.failure_watch();
  p_.max_overlap = p_.floor_friction_at_peak = 0;
  p_.next_snapshot = b_.snapshot_strain;
  run_.log.info("from the pile state " + run_.start.state + ", written after the claws stage (velocities dropped)");
}

QuasiStaticBundlePull::Motion QuasiStaticBundlePull::balance() {
  const std::vector<Vec3> before = sys_.spheres.x;
  qs_.restart();
  qs_.equilibrate();
  Motion m;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const double motion = (sys_.spheres.x[i] - before[i]).norm();
    if (motion > m.largest) m = {motion, i};
  }
  return m;
}

double QuasiStaticBundlePull::particle_speed(std::size_t sphere, const std::vector<Vec3>& v) const {
  const Particle& owner = sys_.particles[static_cast<std::size_t>(sys_.spheres.particle[sphere])];
  double speed = 0;
  for (int i = owner.first_sphere; i < owner.first_sphere + owner.sphere_count; ++i)
    speed = std::max(speed, v[static_cast<std::size_t>(i)].norm());
  return speed;
}

void QuasiStaticBundlePull::hand_over() {
  // The explicit path's velocities at the save, which the quasi-static path drops: a staple that
  // the balance moves far was often still tipping or sliding there, slowly enough to pass the
  // settle criteria (a mean kinetic energy and a largest net force).
  const std::vector<Vec3> saved_velocities = sys_.spheres.v;
  const Motion first = balance();
  handoff_motion_ = first.largest / sc_.d;
  const IncrementRecord& record = qs_.last();
  std::string sphere = run_.model->sphere_name(static_cast<int>(first.sphere));
  run_.log.info(format("handoff: the saved pile balanced under gravity in %d solves (%d iterations); largest motion "
                       "%.3g d (%s)",
                       record.solves, record.iterations, handoff_motion_, sphere.c_str()));
  if (handoff_motion_ > kHandoffMotion)
    throw InvariantError(format("the pile state %s is not near an equilibrium: balancing it moved %s by %.3g d "
                                "(more than %g d); in the saved state the fastest sphere of that particle moved at "
                                "%.3g m/s; settle the pile longer on the explicit path "
                                "(bundle_test.settle_energy, settle_force)",
                                run_.start.state.c_str(), sphere.c_str(), handoff_motion_, kHandoffMotion,
                                particle_speed(first.sphere, saved_velocities)));
  auto& boundaries = run_.model->boundary_contacts()->boundaries();
  for (std::size_t k : roles_.side_walls) boundaries[k]->active = false;
  const Motion walls_off = balance();
  walls_off_motion_ = walls_off.largest / sc_.d;
  sphere = run_.model->sphere_name(static_cast<int>(walls_off.sphere));
  run_.log.info(format("side walls removed: the pile balanced again, largest motion %.3g d (%s)", walls_off_motion_,
                       sphere.c_str()));
  out_.snapshot(p_, 0, qs_.forces(), "", "");
}

double QuasiStaticBundlePull::claw_force(const std::vector<std::size_t>& claw) const {
  double total = 0;
  for (std::size_t k : claw) total += qs_.reaction(run_.model->boundary_contacts()->boundaries()[k]->name()).x();
  return total;
}

bool QuasiStaticBundlePull::add_row() {
  const double strain = qs_.load() / b_.claw_separation;
  run_.check_health(format("strain %.4g", strain), qs_.max_overlap());
  const double fa = claw_force(roles_.claw_a), fb = claw_force(roles_.claw_b), force = 0.5 * (fb - fa);
  const double friction = roles_.floor_friction(*run_.model->boundary_contacts(), sc_.k_t);
  const double overlap = qs_.max_overlap() / sc_.d;
  const bool connected = roles_.claws_connected(sys_, *run_.model);
  const IncrementRecord& r = qs_.last();
  std::vector<double> row = {strain, qs_.load(), force, force / sc_.force_unit, fa, fb, friction,
                             connected ? 1.0 : 0.0, overlap, double(r.stick + r.slip)};
  for (double v : path_->series_values()) row.push_back(v);
  force_->add_row(row);
  p_.max_overlap = std::max(p_.max_overlap, overlap);
  const double peak_before = p_.watch.peak;
  const bool failed = p_.watch.add(strain, force, connected);
  const bool at_peak = p_.watch.peak > peak_before;
  if (at_peak) p_.floor_friction_at_peak = friction;
  path_->after_row(at_peak);
  if (strain >= p_.next_snapshot) {
    out_.snapshot(p_, strain, qs_.forces(), "", "");
    out_.write_pile_state(p_, *states_, format("pull_%03d.state", int(p_.state_rows)), strain, 0);
    while (p_.next_snapshot <= strain) p_.next_snapshot += b_.snapshot_strain;
  }
  return failed || strain >= b_.max_strain;
}

void QuasiStaticBundlePull::finish() {
  p_.stage = BundleStage::Done;
  const double strain = qs_.load() / b_.claw_separation;
  out_.snapshot(p_, strain, qs_.forces(), "bundle_final.png",
                format("%d staples, quasi-static pull, strain %.3g", b_.count, strain));
  out_.write_pile_state(p_, *states_, "final.state", strain, 0);
  std::vector<std::pair<std::string, double>> columns = {{"handoff_motion_over_d", handoff_motion_},
                                                         {"walls_off_motion_over_d", walls_off_motion_}};
  const std::vector<std::string> names = path_->summary_columns();
  const std::vector<double> values = path_->summary_values();
  for (std::size_t k = 0; k < names.size(); ++k) columns.emplace_back(names[k], values[k]);
  out_.write_result(p_, columns, ", quasi-static");
  run_.log.info(path_->end_text() + format("; wall time %s; outputs in %s", format_duration(p_.wall[2]).c_str(),
                                           run_.out_dir.c_str()));
}

}  // namespace

int run_bundle_pull_quasistatic(RunSetup& run, const BundleSpec& spec) {
  TANGLE_CHECK(run.quasistatic, "the quasi-static bundle pull needs the quasi-static path");
  QuasiStaticBundlePull pull(run, spec);
  return pull.execute();
}

}  // namespace tangle
