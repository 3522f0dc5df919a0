// The stages of the bundle tensile test (docs/design.md §4.3) on the explicit path: pour and
// settle, lower the claws and settle, remove the side walls, pull to failure. The run writes its
// force series as it goes, pictures and snapshots at the end of each stage, a pile state after
// each settling stage (to pull the same pile again: --from) and a checkpoint at each stage end,
// at a wall-clock interval and on a stop signal (to resume: --resume). A resumed run continues
// bit for bit: every decision depends on the simulated state and time only.
#include <algorithm>
#include <cmath>
#include <memory>

#include "protocols/bundle_test.hpp"
#include "protocols/run_setup.hpp"
#include "src/analysis/load_path.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"
#include "src/io/plot.hpp"
#include "src/io/state_file.hpp"
#include "src/io/stop_request.hpp"
#include "src/io/vtk.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

enum class Stage : std::int64_t { Pour = 0, Claws = 1, Pull = 2, Done = 3 };

const char* stage_name(Stage s) {
  static const char* names[] = {"pour", "claws", "pull", "done"};
  return names[static_cast<int>(s)];
}

/// Whether a settling stage settled: not yet, unsettled at its time limit, settled.
enum class Settled : std::int64_t { Pending = -1, No = 0, Yes = 1 };

/// What the run has done, saved in its states.
struct BundleProgress {
  Stage stage = Stage::Pour;
  double stage_start = 0;             ///< simulated time the stage began [s]
  bool lowering = false;              ///< claws stage: the claws are still going down
  double claws_stop = 0;              ///< when they stop [s]
  double next_sample = 0;             ///< strain of the next row
  double next_snapshot = 0;           ///< strain of the next snapshot
  FailureWatch watch;
  double floor_friction_at_peak = 0;
  Settled settled[2] = {Settled::Pending, Settled::Pending};  ///< pour, claws
  double settle_end[2] = {0, 0};      ///< simulated times the settling stages ended [s]
  double wall[3] = {0, 0, 0};         ///< wall time spent in each stage [s]
  double max_overlap = 0;             ///< largest overlap over d in the pull
  double packing_fraction = 0, pile_height = 0;
  std::int64_t force_rows = 0, stage_rows = 0, state_rows = 0;
  std::vector<VtkSeries::Entry> snapshots;

  void write(StateWriter& out) const {
    out.section("bundle progress");
    out.put(static_cast<std::int64_t>(stage));
    for (double v : {stage_start, claws_stop, next_sample, next_snapshot, watch.peak, watch.strain_at_peak,
                     floor_friction_at_peak, watch.below_since, watch.strain_at_failure, settle_end[0], settle_end[1],
                     wall[0], wall[1], wall[2], max_overlap, packing_fraction, pile_height})
      out.put(v);
    for (std::int64_t v : {std::int64_t(lowering), static_cast<std::int64_t>(watch.failure),
                           static_cast<std::int64_t>(settled[0]), static_cast<std::int64_t>(settled[1]), force_rows,
                           stage_rows, state_rows})
      out.put(v);
    out.put(static_cast<std::int64_t>(snapshots.size()));
    for (const VtkSeries::Entry& e : snapshots) {
      out.put(e.time);
      out.put(e.spheres);
      out.put(e.boundaries);
    }
  }

  void read(StateReader& in) {
    in.section("bundle progress");
    const std::int64_t s = in.get_int();
    if (s < 0 || s > 3) throw InputError("state file " + in.path() + ": damaged stage");
    stage = static_cast<Stage>(s);
    for (double* v : {&stage_start, &claws_stop, &next_sample, &next_snapshot, &watch.peak, &watch.strain_at_peak,
                      &floor_friction_at_peak, &watch.below_since, &watch.strain_at_failure, &settle_end[0],
                      &settle_end[1], &wall[0], &wall[1], &wall[2], &max_overlap, &packing_fraction, &pile_height})
      *v = in.get_double();
    lowering = in.get_int() != 0;
    const std::int64_t failure = in.get_int();
    if (failure < 0 || failure > 2) throw InputError("state file " + in.path() + ": damaged failure state");
    watch.failure = static_cast<BundleFailure>(failure);
    settled[0] = static_cast<Settled>(in.get_int());
    settled[1] = static_cast<Settled>(in.get_int());
    force_rows = in.get_int();
    stage_rows = in.get_int();
    state_rows = in.get_int();
    snapshots.resize(static_cast<std::size_t>(std::max<std::int64_t>(0, in.get_int())));
    for (VtkSeries::Entry& e : snapshots) {
      e.time = in.get_double();
      e.spheres = in.get_string();
      e.boundaries = in.get_string();
    }
  }
};

const std::vector<std::string> kForceColumns = {
    "strain",         "separation_m",     "force_N",          "force_over_El2",     "claw_A_N",
    "claw_B_N",       "floor_friction_N", "claws_connected",  "kinetic_energy_J",   "max_overlap_over_d",
    "contacts",       "time_s"};
/// kBundleStatesTable: the pile states written during the run, for analysis (tangle analyze).
const std::vector<std::string> kStateColumns = {"stage", "strain", "time_s", "file"};
const std::vector<std::string> kStageColumns = {"stage",         "time_s",       "kinetic_energy_over_Wd",
                                                "net_force_over_W", "contacts",  "wall_time_s"};

class BundleRun {
 public:
  BundleRun(RunSetup& run, const BundleSpec& spec);
  int execute();

 private:
  // stages
  void start();
  void settle_chunk();
  void end_settling();
  void begin_claws();
  void lower_claws();
  void stop_blocked_rods();
  void log_blocked_rods();
  void begin_pull();
  void pull_sample();
  void finish();
  // measurements
  double staple_kinetic_energy() const;
  double largest_net_force() const;
  double claw_force(char claw) const;
  double floor_friction() const;
  bool claws_connected() const;
  double separation() const;
  // outputs and states
  void snapshot(const std::string& picture);
  VtkBoundaries boundary_geometry() const;
  void write_pile_state(const std::string& file, double strain);
  void write_checkpoint() const;
  void read_state(const std::string& path, bool resume);
  void open_tables();
  void stage_row(double ke_ratio, double force_ratio);
  void status(const std::string& line);

  RunSetup& run_;
  const BundleSpec& b_;
  ExplicitSolver& solver_;
  Model& model_;
  System& sys_;
  BundleProgress p_;
  double weight_, d_, l_, force_unit_, t_free_fall_, k_t_;
  long chunk_steps_ = 1;
  std::vector<std::size_t> claw_a_, claw_b_, side_walls_;
  std::size_t floor_ = 0;
  std::unique_ptr<CsvTable> force_, stages_, states_;
  VtkSeries vtk_;
  double wall_mark_ = 0, last_checkpoint_ = 0, last_status_ = -1e30;
};

BundleRun::BundleRun(RunSetup& run, const BundleSpec& spec)
    : run_(run), b_(spec), solver_(*run.solver), model_(*run.model), sys_(run.built.system),
      vtk_(run.out_dir, "bundle") {
  const ShapeSpec& shape = run.scene.shapes.at(b_.shape);
  l_ = find_shape_kind(shape.kind)->reference_length(shape.values);
  weight_ = staple_weight(run.scene, b_);
  force_unit_ = weight_ * b_.weight_ratio;  // E l^2
  d_ = shape.sphere_diameter;
  const double g = -run.scene.table("gravity")->vec("acceleration").z();
  t_free_fall_ = std::sqrt(2 * b_.box.z() / g);
  chunk_steps_ = std::max(1L, std::lround(0.05 * t_free_fall_ / solver_.time_step()));
  const ValueTable& contact = *run.scene.table("contact");
  k_t_ = contact.number("tangential_ratio") * contact.number("normal_stiffness");
  const auto& boundaries = model_.boundary_contacts()->boundaries();
  for (std::size_t k = 0; k < boundaries.size(); ++k) {
    const std::string& name = boundaries[k]->name();
    if (name == "floor") floor_ = k;
    else if (name.rfind("side_", 0) == 0) side_walls_.push_back(k);
    else if (name.rfind("claw_A_", 0) == 0) claw_a_.push_back(k);
    else if (name.rfind("claw_B_", 0) == 0) claw_b_.push_back(k);
  }
  run_.log.info(format("bundle test: %d staples of '%s', weight ratio E l^2/(m g) = %g: W = %.4g N per staple, "
                       "g = %.4g m/s^2 at the run's masses, free-fall time of the box %.3g s",
                       b_.count, b_.shape.c_str(), b_.weight_ratio, weight_, g, t_free_fall_));
}

// ---- the stages --------------------------------------------------------------------------

int BundleRun::execute() {
  const StopSignalScope catch_stop;
  start();
  wall_mark_ = last_checkpoint_ = wall_seconds();
  Progress progress(run_.log, "bundle", b_.max_strain, 2.0, Progress::Total::UpperBound);
  while (p_.stage != Stage::Done) {
    const Stage stage = p_.stage;
    if (stage == Stage::Pour) settle_chunk();
    else if (stage == Stage::Claws) (p_.lowering ? lower_claws() : settle_chunk());
    else pull_sample();
    const double now = wall_seconds();
    p_.wall[static_cast<int>(stage)] += now - wall_mark_;
    wall_mark_ = now;
    if (stage == Stage::Pull) progress.update(p_.next_sample - b_.sample_strain, format("peak %.4g N", p_.watch.peak));
    if (stop_requested()) {
      write_checkpoint();
      run_.log.info(format("stopped by signal %d in the %s stage at t = %.6g s; checkpoint written: resume with "
                           "`tangle run --resume %s`",
                           stop_signal(), stage_name(p_.stage), solver_.time(), run_.out_dir.c_str()));
      return kExitInterrupted;
    }
    if (p_.stage != Stage::Done && now - last_checkpoint_ > b_.checkpoint_interval) {
      write_checkpoint();
      last_checkpoint_ = now;
    }
  }
  finish();
  return 0;
}

void BundleRun::start() {
  if (run_.resuming() || !run_.start.state.empty()) {
    read_state(run_.start.state, run_.resuming());
    return;
  }
  open_tables();
  solver_.set_local_damping(b_.pour_damping);
  run_.log.info(format("pour: %d staples inserted %s, settling with local damping %g (checked every %ld steps)",
                       b_.count, b_.rain ? "in a column above the box" : "in the box", b_.pour_damping, chunk_steps_));
}

/// One chunk of a settling stage; ends it when the pile has settled or the time is up.
void BundleRun::settle_chunk() {
  for (long k = 0; k < chunk_steps_; ++k) solver_.step();
  run_.check_health(format("%s stage, t = %.6g s", stage_name(p_.stage), solver_.time()));
  const double ke = staple_kinetic_energy() / (weight_ * d_), force = largest_net_force() / weight_;
  stage_row(ke, force);
  status(format("%s: t = %.4g s (at most %.4g s), kinetic energy %.3g W d (settled below %g), net force %.3g W "
                "(below %g)",
                stage_name(p_.stage), solver_.time() - p_.stage_start, b_.settle_time * t_free_fall_, ke,
                b_.settle_energy, force, b_.settle_force));
  const bool settled = ke < b_.settle_energy && force < b_.settle_force;
  const bool late = solver_.time() - p_.stage_start > b_.settle_time * t_free_fall_;
  if (!settled && !late) return;
  const int k = p_.stage == Stage::Pour ? 0 : 1;
  p_.settled[k] = settled ? Settled::Yes : Settled::No;
  p_.settle_end[k] = solver_.time();
  if (settled)
    run_.log.info(format("%s settled at t = %.6g s: kinetic energy %.3g W d per staple, net force %.3g W",
                         stage_name(p_.stage), solver_.time(), ke, force));
  else
    run_.log.warn(format("%s did not settle within %g free-fall times (t = %.6g s): kinetic energy %.3g W d per "
                         "staple (limit %g), net force %.3g W (limit %g); going on",
                         stage_name(p_.stage), b_.settle_time, solver_.time(), ke, b_.settle_energy, force,
                         b_.settle_force));
  end_settling();
}

void BundleRun::end_settling() {
  if (p_.stage == Stage::Pour) {
    const Box container{Vec3(-0.5 * b_.box.x(), -0.5 * b_.box.y(), 0), Vec3(0.5 * b_.box.x(), 0.5 * b_.box.y(), b_.box.z())};
    p_.pile_height = pile_height(sys_.spheres, container);
    p_.packing_fraction = packing_fraction(sys_, run_.scene, container);
    run_.log.info(format("poured pile: height %.4g m, packing fraction %.4g", p_.pile_height, p_.packing_fraction));
    snapshot("bundle_poured.png");
    write_pile_state("poured.state", 0);
    run_.log.info("pile state: " + run_.path("poured.state"));
    begin_claws();
  } else {
    snapshot("bundle_clawed.png");
    write_pile_state("clawed.state", 0);
    run_.log.info("pile state: " + run_.path("clawed.state"));
    begin_pull();
  }
  write_checkpoint();
  last_checkpoint_ = wall_seconds();
}

/// The claws start just above the settled pile (they waited above everything inserted) and go
/// down to the clearance above the floor.
void BundleRun::begin_claws() {
  p_.stage = Stage::Claws;
  p_.stage_start = solver_.time();
  double top = 0;
  for (std::size_t i = 0; i < sys_.spheres.size(); ++i) top = std::max(top, sys_.spheres.x[i].z() + sys_.spheres.radius[i]);
  const double start = top + b_.claw_radius + d_, drop = start - b_.claw_clearance;
  const double ramp = 2 * b_.claw_radius / b_.claw_speed;
  auto& boundaries = model_.boundary_contacts()->boundaries();
  for (const auto* claw : {&claw_a_, &claw_b_})
    for (std::size_t k : *claw) {
      const Rod& rod = dynamic_cast<const Rod&>(*boundaries[k]);
      boundaries[k]->translate(Vec3(0, 0, start - rod.bottom()));
      solver_.set_boundary_motion(k, Vec3(0, 0, -b_.claw_speed), ramp);
    }
  p_.lowering = true;
  p_.claws_stop = solver_.time() + drop / b_.claw_speed + 0.5 * ramp;
  run_.log.info(format("claws: %d + %d rods lowered by %.4g m at %g m/s", int(claw_a_.size()), int(claw_b_.size()),
                       drop, b_.claw_speed));
}

/// The claws go down until their tips reach the clearance above the floor, then stop; a rod
/// that meets a staple it cannot push aside stops where it is.
void BundleRun::lower_claws() {
  for (long k = 0; k < chunk_steps_ && p_.lowering; ++k) {
    solver_.step();
    stop_blocked_rods();
    if (solver_.time() + 0.5 * solver_.time_step() >= p_.claws_stop) {
      for (const auto* claw : {&claw_a_, &claw_b_})
        for (std::size_t c : *claw) solver_.set_boundary_motion(c, Vec3::Zero(), 0);
      p_.lowering = false;
      p_.stage_start = solver_.time();
      log_blocked_rods();
    }
  }
  run_.check_health(format("lowering the claws, t = %.6g s", solver_.time()));
  status(format("claws: lowering, %.0f %% of the way", 100 * std::min(1.0, (solver_.time() - p_.stage_start) /
                                                                             (p_.claws_stop - p_.stage_start))));
  stage_row(staple_kinetic_energy() / (weight_ * d_), largest_net_force() / weight_);
}

/// Stops each moving rod that presses a sphere by more than claw_stop_overlap d (decided on
/// the state alone, so a resumed run stops it at the same step).
void BundleRun::stop_blocked_rods() {
  const BoundaryTerm& term = *model_.boundary_contacts();
  const Spheres& s = sys_.spheres;
  for (std::size_t c = 0; c < term.candidate_count(); ++c) {
    const std::size_t k = term.candidate_boundary(c);
    const Boundary& rod = *term.boundaries()[k];
    if (!(rod.velocity.z() < 0)) continue;
    const int i = term.candidate_sphere(c);
    if (rod.overlap(s.x[i], s.radius[i]) > b_.claw_stop_overlap * 2 * s.radius[i])
      solver_.set_boundary_motion(k, Vec3::Zero(), 0);
  }
}

/// Says which rods stopped above the clearance.
void BundleRun::log_blocked_rods() {
  const auto& boundaries = model_.boundary_contacts()->boundaries();
  std::string stopped;
  int count = 0;
  for (const auto* claw : {&claw_a_, &claw_b_})
    for (std::size_t k : *claw) {
      const double tip = dynamic_cast<const Rod&>(*boundaries[k]).bottom();
      if (tip > b_.claw_clearance + 1e-3 * d_) {
        stopped += (count++ ? ", " : "") + boundaries[k]->name() + format(" at %.3g m", tip);
      }
    }
  if (count)
    run_.log.info(format("claws: %d rods stopped above the clearance, each where it pressed a staple it could not "
                         "push aside by %g d: %s",
                         count, b_.claw_stop_overlap, stopped.c_str()));
}

void BundleRun::begin_pull() {
  auto& boundaries = model_.boundary_contacts()->boundaries();
  for (std::size_t k : side_walls_) boundaries[k]->active = false;
  p_.stage = Stage::Pull;
  p_.stage_start = solver_.time();
  solver_.set_local_damping(b_.pull_damping);
  const double ramp = 2 * b_.ramp_strain * b_.claw_separation / b_.pull_speed;
  for (std::size_t k : claw_a_) solver_.set_boundary_motion(k, Vec3(-0.5 * b_.pull_speed, 0, 0), ramp);
  for (std::size_t k : claw_b_) solver_.set_boundary_motion(k, Vec3(0.5 * b_.pull_speed, 0, 0), ramp);
  run_.log.info(format("pull: side walls removed, claws moving apart at %g m/s (reached over strain %g), local "
                       "damping %g, rows every strain %g, up to strain %g",
                       b_.pull_speed, b_.ramp_strain, b_.pull_damping, b_.sample_strain, b_.max_strain));
  p_.next_sample = 0;
  p_.next_snapshot = b_.snapshot_strain;
  p_.watch = FailureWatch{b_.failure_fraction, b_.failure_strain};
  pull_sample();
}

/// Steps to the next row of the force series and records it; decides failure.
void BundleRun::pull_sample() {
  while (separation() < p_.next_sample * b_.claw_separation) solver_.step();
  const double strain = separation() / b_.claw_separation;
  run_.check_health(format("strain %.4g", strain));
  const double fa = claw_force('A'), fb = claw_force('B'), force = 0.5 * (fb - fa);
  const double friction = floor_friction(), overlap = solver_.last_stats().max_overlap / d_;
  const bool connected = claws_connected();
  if (!std::isfinite(force)) throw InvariantError(format("non-finite claw force at strain %.4g", strain));
  force_->add_row({strain, separation(), force, force / force_unit_, fa, fb, friction, connected ? 1.0 : 0.0,
                   solver_.kinetic_energy(), overlap, double(solver_.last_stats().active_contacts), solver_.time()});
  p_.force_rows = static_cast<std::int64_t>(force_->rows());
  p_.max_overlap = std::max(p_.max_overlap, overlap);
  const double peak_before = p_.watch.peak;
  const bool failed = p_.watch.add(strain, force, connected);
  if (p_.watch.peak > peak_before) p_.floor_friction_at_peak = friction;
  if (strain >= p_.next_snapshot) {
    snapshot("");
    write_pile_state(format("pull_%03d.state", int(p_.state_rows)), strain);
    while (p_.next_snapshot <= strain) p_.next_snapshot += b_.snapshot_strain;
  }
  p_.next_sample += b_.sample_strain;
  if (failed || strain >= b_.max_strain) p_.stage = Stage::Done;
}

void BundleRun::finish() {
  snapshot("bundle_final.png");
  write_pile_state("final.state", separation() / b_.claw_separation);
  const ShapeSpec& shape = run_.scene.shapes.at(b_.shape);
  const FailureWatch& w = p_.watch;
  const bool failed = w.failure != BundleFailure::None;
  const std::vector<std::pair<std::string, double>> summary = {
      {"theta_deg", shape.values.has("theta") ? shape.values.number("theta") : 0.0},
      {"mu", run_.scene.table("contact")->number("friction")},
      {"count", double(b_.count)},
      {"seed", double(b_.seed)},
      {"packing_fraction", p_.packing_fraction},
      {"pile_height_m", p_.pile_height},
      {"weight_N", weight_},
      {"pour_settled", double(p_.settled[0] == Settled::Yes)},
      {"claws_settled", double(p_.settled[1] == Settled::Yes)},
      {"strength_N", w.peak},
      {"strength_over_El2", w.peak / force_unit_},
      {"strain_at_peak", w.strain_at_peak},
      {"failed", double(failed)},
      {"failure", double(static_cast<int>(w.failure))},
      {"strain_at_failure", failed ? w.strain_at_failure : b_.max_strain},
      {"floor_friction_at_peak_N", p_.floor_friction_at_peak},
      {"max_overlap_over_d", p_.max_overlap},
      {"pull_speed_m_s", b_.pull_speed},
      {"mass_scale", run_.scene.table("solver")->number("mass_scale")},
      {"steps", double(solver_.steps())},
      {"wall_pour_s", p_.wall[0]},
      {"wall_claws_s", p_.wall[1]},
      {"wall_pull_s", p_.wall[2]},
      {"wall_time_s", p_.wall[0] + p_.wall[1] + p_.wall[2]}};
  std::vector<std::string> columns;
  std::vector<double> values;
  for (const auto& [c, v] : summary) {
    columns.push_back(c);
    values.push_back(v);
  }
  CsvTable table(run_.path("bundle_summary.csv"), columns);
  table.add_row(values);
  table.flush();
  run_.plot("bundle_force.csv", "bundle_force.png", "strain", "force_N",
            format("Bundle of %d staples, theta = %g deg", b_.count, summary[0].second), "strain u / L0", "F [N]");
  const char* why[] = {"not failed by the largest strain", "the force stayed below the failure fraction of the peak",
                       "no chain of contacts joined the claws"};
  run_.log.info(format("bundle strength %.5g N (F/(E l^2) = %.4e) at strain %.4g; %s%s; floor friction at the "
                       "peak %.4g N; largest overlap %.3g d",
                       w.peak, w.peak / force_unit_, w.strain_at_peak, why[static_cast<int>(w.failure)],
                       failed ? format(" from strain %.4g", w.strain_at_failure).c_str() : "",
                       p_.floor_friction_at_peak, p_.max_overlap));
  run_.log.info(format("%ld steps; wall time pour %s, claws %s, pull %s; outputs in %s", solver_.steps(),
                       format_duration(p_.wall[0]).c_str(), format_duration(p_.wall[1]).c_str(),
                       format_duration(p_.wall[2]).c_str(), run_.out_dir.c_str()));
}

// ---- measurements ------------------------------------------------------------------------

double BundleRun::staple_kinetic_energy() const { return solver_.kinetic_energy() / std::max(1, b_.count); }

/// The largest norm of the net force on one staple (sum over its spheres) [N].
double BundleRun::largest_net_force() const {
  std::vector<Vec3> net(sys_.particles.size(), Vec3::Zero());
  const std::vector<Vec3>& f = solver_.forces();
  for (std::size_t i = 0; i < f.size(); ++i) net[sys_.spheres.particle[i]] += f[i];
  double largest = 0;
  for (const Vec3& n : net) largest = std::max(largest, n.norm());
  return largest;
}

/// The x reaction of claw 'A' or 'B': the sum of its rods' contact forces on the spheres [N].
double BundleRun::claw_force(char claw) const {
  double total = 0;
  for (std::size_t k : claw == 'A' ? claw_a_ : claw_b_) total += model_.boundary_contacts()->reaction(k).x();
  return total;
}

/// The sum of the tangential forces of the floor's contacts, k_t |xi| (capped by mu F_n) [N].
double BundleRun::floor_friction() const {
  const BoundaryTerm& term = *model_.boundary_contacts();
  double total = 0;
  for (std::size_t c = 0; c < term.candidate_count(); ++c)
    if (term.candidate_boundary(c) == floor_ && term.history(c).fn > 0) total += k_t_ * term.history(c).xi.norm();
  return total;
}

/// Whether a chain of touching staples joins a staple touching claw A to one touching claw B.
bool BundleRun::claws_connected() const {
  const std::size_t n = sys_.particles.size();
  std::vector<char> touches_a(n, 0), touches_b(n, 0);
  const BoundaryTerm& term = *model_.boundary_contacts();
  auto in = [](const std::vector<std::size_t>& set, std::size_t k) { return std::find(set.begin(), set.end(), k) != set.end(); };
  for (std::size_t c = 0; c < term.candidate_count(); ++c) {
    if (!(term.history(c).fn > 0)) continue;
    const int particle = sys_.spheres.particle[term.candidate_sphere(c)];
    if (in(claw_a_, term.candidate_boundary(c))) touches_a[particle] = 1;
    if (in(claw_b_, term.candidate_boundary(c))) touches_b[particle] = 1;
  }
  std::vector<std::pair<int, int>> touching;
  if (const SphereContactTerm* contacts = model_.sphere_contacts()) {
    const PairList& pairs = contacts->pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = sys_.spheres.particle[pairs[k].first], b = sys_.spheres.particle[pairs[k].second];
      if (a != b && contacts->history().fn[k] > 0) touching.emplace_back(a, b);
    }
  }
  return analysis::joined(n, touches_a, touches_b, touching);
}

/// The growth of the claws' separation since the pull started (the stage's start) [m].
double BundleRun::separation() const {
  const double ramp = 2 * b_.ramp_strain * b_.claw_separation / b_.pull_speed;
  return b_.pull_speed * ramp_integral(solver_.time() - p_.stage_start, ramp);
}

// ---- outputs and states ------------------------------------------------------------------

void BundleRun::stage_row(double ke_ratio, double force_ratio) {
  stages_->add_row({double(static_cast<int>(p_.stage)), solver_.time(), ke_ratio, force_ratio,
                    double(solver_.last_stats().active_contacts), p_.wall[0] + p_.wall[1] + p_.wall[2]});
  p_.stage_rows = static_cast<std::int64_t>(stages_->rows());
}

/// A progress line of a stage without a known end, at most every two seconds.
void BundleRun::status(const std::string& line) {
  const double now = wall_seconds();
  if (now - last_status_ < 2) return;
  last_status_ = now;
  run_.log.status(line + "  elapsed " + format_duration(p_.wall[0] + p_.wall[1] + p_.wall[2]));
}

/// The walls and claws as plain geometry, framed around the pile and the claws.
VtkBoundaries BundleRun::boundary_geometry() const {
  VtkBoundaries out;
  double hx = 0.5 * b_.box.x();
  for (const auto* claw : {&claw_a_, &claw_b_})
    for (std::size_t k : *claw)
      hx = std::max(hx, std::abs(model_.boundary_contacts()->boundaries()[k]->position().x()) + l_);
  const double top = b_.claw_start_height(d_) + l_;
  const VtkBox frame{Vec3(-hx, -0.5 * b_.box.y() - l_, 0), Vec3(hx, 0.5 * b_.box.y() + l_, top)};
  for (const auto& boundary : model_.boundary_contacts()->boundaries()) {
    if (!boundary->active) continue;
    if (const auto* wall = dynamic_cast<const Wall*>(boundary.get())) {
      VtkPolygon face = clip_plane_to_box(wall->point(), wall->normal(), frame);
      if (!face.corners.empty()) out.walls.push_back(std::move(face));
    } else if (const auto* rod = dynamic_cast<const Rod*>(boundary.get())) {
      const Vec3 axis = rod->axis();
      const double bottom = std::isfinite(rod->bottom()) ? rod->bottom() : 0.0;
      out.rods.push_back({Vec3(axis.x(), axis.y(), bottom), Vec3(axis.x(), axis.y(), top), rod->radius()});
    }
  }
  return out;
}

/// A VTK snapshot, and its picture when `picture` names one.
void BundleRun::snapshot(const std::string& picture) {
  if (!run_.scene.output.vtk) return;
  const VtkSnapshotFiles files = vtk_.add(solver_.time(), sys_, solver_.forces(), boundary_geometry());
  p_.snapshots = vtk_.entries();
  if (picture.empty() || !run_.scene.output.plots) return;
  const std::string title = format("%d staples, %s, t = %.4g s", b_.count, stage_name(p_.stage), solver_.time());
  const std::string problem = render_snapshot({files.spheres, files.boundaries, run_.path(picture), title});
  if (problem.empty()) run_.log.info("picture: " + run_.path(picture));
  else run_.log.warn("picture " + picture + " not drawn: " + problem);
}

/// The pile: spheres, contacts and boundaries, and the progress, for pulling it again (--from,
/// after a settling stage) and for analysis (listed in bundle_states.csv).
void BundleRun::write_pile_state(const std::string& file, double strain) {
  StateWriter out;
  write_spheres(out, sys_);
  model_.write_state(out);
  p_.write(out);
  out.write(run_.path(file));
  states_->add_text_row({stage_name(p_.stage), format_number(strain), format_number(solver_.time()), file});
  p_.state_rows = static_cast<std::int64_t>(states_->rows());
}

void BundleRun::open_tables() {
  force_ = std::make_unique<CsvTable>(run_.path("bundle_force.csv"), kForceColumns, CsvWrite::Streamed);
  stages_ = std::make_unique<CsvTable>(run_.path("bundle_stages.csv"), kStageColumns, CsvWrite::Streamed);
  states_ = std::make_unique<CsvTable>(run_.path(kBundleStatesTable), kStateColumns, CsvWrite::Streamed);
}

void BundleRun::write_checkpoint() const {
  StateWriter out;
  write_spheres(out, sys_);
  model_.write_state(out);
  solver_.write_state(out);
  p_.write(out);
  out.write(run_.path("checkpoint.state"));
}

/// A checkpoint of this run (resume: everything, the series continued) or a pile state of
/// another (the stage after it starts anew at t = 0).
void BundleRun::read_state(const std::string& path, bool resume) {
  StateReader in(path);
  read_spheres(in, sys_);
  model_.read_state(in);
  if (resume) solver_.read_state(in);
  p_.read(in);
  in.finish();
  if (resume) {
    force_ = std::make_unique<CsvTable>(CsvTable::continued(run_.path("bundle_force.csv"), kForceColumns, p_.force_rows));
    stages_ = std::make_unique<CsvTable>(CsvTable::continued(run_.path("bundle_stages.csv"), kStageColumns, p_.stage_rows));
    states_ = std::make_unique<CsvTable>(CsvTable::continued(run_.path(kBundleStatesTable), kStateColumns, p_.state_rows));
    vtk_.restore(p_.snapshots);
    run_.log.info(format("resumed in the %s stage at t = %.6g s (%ld steps)", stage_name(p_.stage), solver_.time(),
                         solver_.steps()));
    return;
  }
  open_tables();
  p_.snapshots.clear();
  // The wall times are this run's: the stages that made the pile are in its own run's summary.
  p_.wall[0] = p_.wall[1] = p_.wall[2] = 0;
  run_.log.info(format("from the pile state %s, written after the %s stage", path.c_str(), stage_name(p_.stage)));
  if (p_.stage == Stage::Pour) begin_claws();
  else if (p_.stage == Stage::Claws) begin_pull();
  else throw InputError("state file " + path + ": not a pile state (written in the " + stage_name(p_.stage) + " stage)");
}

}  // namespace

int run_bundle_stages(RunSetup& run, const BundleSpec& spec) {
  if (!run.solver)
    throw InputError("the bundle test runs on the explicit path (solver.kind = \"explicit\")");
  BundleRun bundle(run, spec);
  return bundle.execute();
}

}  // namespace tangle
