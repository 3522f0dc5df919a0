// The stages of the bundle tensile test (docs/design.md §4.3) on the explicit path: pour and
// settle, lower the claws and settle, remove the side walls, pull to failure. The run writes its
// force series as it goes, pictures and snapshots at the end of each stage, a pile state after
// each settling stage (to pull the same pile again: --from) and a checkpoint at each stage end,
// at a wall-clock interval and on a stop signal (to resume: --resume). A resumed run continues
// bit for bit: every decision depends on the simulated state and time only.
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "protocols/bundle_pile.hpp"
#include "protocols/bundle_test.hpp"
#include "protocols/run_setup.hpp"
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

/// The columns of bundle_force.csv on the explicit path: the common ones and its own.
std::vector<std::string> force_columns() {
  std::vector<std::string> c = bundle_force_columns();
  c.insert(c.end(), {"kinetic_energy_J", "time_s"});
  return c;
}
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
  void start_growing_claws();
  void start_lowering_claws();
  void insert_claws();
  Rod& claw_rod(std::size_t boundary);
  std::vector<char> pressed_rods() const;
  void grow_claws();
  void stop_blocked_rods();
  void log_blocked_rods();
  void begin_pull();
  void pull_sample();
  void finish();
  // measurements
  double staple_kinetic_energy() const;
  double largest_net_force(int* staple = nullptr) const;
  std::string describe_staple(int staple) const;
  double claw_force(char claw) const;
  double separation() const;
  // outputs and states
  void snapshot(const std::string& picture);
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
  const BundleScales sc_;
  double t_free_fall_;
  long chunk_steps_ = 1;
  BundleBoundaries roles_;
  std::unique_ptr<CsvTable> force_, stages_, states_;
  BundleOutputs out_;
  double wall_mark_ = 0, last_checkpoint_ = 0, last_status_ = -1e30;
};

BundleRun::BundleRun(RunSetup& run, const BundleSpec& spec)
    : run_(run), b_(spec), solver_(*run.solver), model_(*run.model), sys_(run.built.system),
      sc_(run.scene, spec),
      roles_(*run.model->boundary_contacts()),
      out_(run, spec, roles_, sc_) {
  const double g = -run.scene.table("gravity")->vec("acceleration").z();
  t_free_fall_ = std::sqrt(2 * b_.box.z() / g);
  chunk_steps_ = std::max(1L, std::lround(0.05 * t_free_fall_ / solver_.time_step()));
  run_.log.info(format("bundle test: %d staples of '%s', weight ratio E l^2/(m g) = %g: W = %.4g N per staple, "
                       "g = %.4g m/s^2 at the run's masses, free-fall time of the box %.3g s",
                       b_.count, b_.shape.c_str(), b_.weight_ratio, sc_.weight, g, t_free_fall_));
}

// ---- the stages --------------------------------------------------------------------------

int BundleRun::execute() {
  const StopSignalScope catch_stop;
  start();
  wall_mark_ = last_checkpoint_ = wall_seconds();
  Progress progress(run_.log, "bundle", b_.max_strain, 2.0, Progress::Total::UpperBound);
  while (p_.stage != BundleStage::Done) {
    const BundleStage stage = p_.stage;
    if (stage == BundleStage::Pour) settle_chunk();
    else if (stage == BundleStage::Claws) (p_.inserting ? insert_claws() : settle_chunk());
    else pull_sample();
    const double now = wall_seconds();
    p_.wall[static_cast<int>(stage)] += now - wall_mark_;
    wall_mark_ = now;
    if (stage == BundleStage::Pull) progress.update(p_.next_sample - b_.sample_strain, format("peak %.4g N", p_.watch.peak));
    if (stop_requested()) {
      write_checkpoint();
      run_.log.info(format("stopped by signal %d in the %s stage at t = %.6g s; checkpoint written: resume with "
                           "`tangle run --resume %s`",
                           stop_signal(), stage_name(p_.stage), solver_.time(), run_.out_dir.c_str()));
      return kExitInterrupted;
    }
    if (p_.stage != BundleStage::Done && now - last_checkpoint_ > b_.checkpoint_interval) {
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
  int unbalanced = 0;
  const double ke = staple_kinetic_energy() / (sc_.weight * sc_.d), force = largest_net_force(&unbalanced) / sc_.weight;
  stage_row(ke, force);
  status(format("%s: t = %.4g s (at most %.4g s), kinetic energy %.3g W d (settled below %g), net force %.3g W "
                "(below %g)",
                stage_name(p_.stage), solver_.time() - p_.stage_start, b_.settle_time * t_free_fall_, ke,
                b_.settle_energy, force, b_.settle_force));
  const bool settled = ke < b_.settle_energy && force < b_.settle_force;
  const bool late = solver_.time() - p_.stage_start > b_.settle_time * t_free_fall_;
  if (!settled && !late) return;
  const int k = p_.stage == BundleStage::Pour ? 0 : 1;
  p_.settled[k] = settled ? Settled::Yes : Settled::No;
  p_.settle_end[k] = solver_.time();
  if (settled)
    run_.log.info(format("%s settled at t = %.6g s: kinetic energy %.3g W d per staple, net force %.3g W",
                         stage_name(p_.stage), solver_.time(), ke, force));
  else
    run_.log.warn(format("%s did not settle within %g free-fall times (t = %.6g s): kinetic energy %.3g W d per "
                         "staple (limit %g), net force %.3g W (limit %g) on %s; going on",
                         stage_name(p_.stage), b_.settle_time, solver_.time(), ke, b_.settle_energy, force,
                         b_.settle_force, describe_staple(unbalanced).c_str()));
  end_settling();
}

void BundleRun::end_settling() {
  if (p_.stage == BundleStage::Pour) {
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
    if (b_.until_clawed) p_.stage = BundleStage::Done;
    else begin_pull();
  }
  write_checkpoint();
  last_checkpoint_ = wall_seconds();
}

/// The claws enter the settled pile, grown in place or lowered from above.
void BundleRun::begin_claws() {
  p_.stage = BundleStage::Claws;
  p_.stage_start = solver_.time();
  p_.inserting = true;
  if (b_.claws_grown) start_growing_claws();
  else start_lowering_claws();
}

/// Each rod stands at its place from the clearance above the floor up, its radius growing
/// from nothing: it pushes the staples in its way aside, never down onto the floor.
void BundleRun::start_growing_claws() {
  for (std::size_t k : roles_.claw_rods()) {
    Rod& rod = claw_rod(k);
    rod.translate(Vec3(0, 0, b_.claw_clearance - rod.bottom()));
    rod.set_radius(1e-3 * b_.claw_radius);
  }
  p_.claws_stop = solver_.time() + b_.claw_growth_limit();
  run_.log.info(format("claws: %d + %d rods grown in place to radius %g m at %g m/s (for at most %.4g s)",
                       int(roles_.claw_a.size()), int(roles_.claw_b.size()), b_.claw_radius, b_.claw_speed,
                       b_.claw_growth_limit()));
}

/// The claws start just above the settled pile (they waited above everything inserted) and go
/// down to the clearance above the floor.
void BundleRun::start_lowering_claws() {
  double top = 0;
  for (std::size_t i = 0; i < sys_.spheres.size(); ++i) top = std::max(top, sys_.spheres.x[i].z() + sys_.spheres.radius[i]);
  const double start = top + b_.claw_radius + sc_.d, drop = start - b_.claw_clearance;
  const double ramp = 2 * b_.claw_radius / b_.claw_speed;
  for (std::size_t k : roles_.claw_rods()) {
    Rod& rod = claw_rod(k);
    rod.translate(Vec3(0, 0, start - rod.bottom()));
    solver_.set_boundary_motion(k, Vec3(0, 0, -b_.claw_speed), ramp);
  }
  p_.claws_stop = solver_.time() + drop / b_.claw_speed + 0.5 * ramp;
  run_.log.info(format("claws: %d + %d rods lowered by %.4g m at %g m/s", int(roles_.claw_a.size()), int(roles_.claw_b.size()),
                       drop, b_.claw_speed));
}

/// The claws grow or go down until they are in place or their time is up; a rod that presses
/// a sphere by more than claw_stop_overlap d stops going down, or pauses growing while it does.
void BundleRun::insert_claws() {
  const std::vector<std::size_t> rods = roles_.claw_rods();
  for (long k = 0; k < chunk_steps_ && p_.inserting; ++k) {
    if (b_.claws_grown) grow_claws();
    solver_.step();
    if (!b_.claws_grown) stop_blocked_rods();
    const bool grown = b_.claws_grown && std::all_of(rods.begin(), rods.end(), [&](std::size_t c) {
                         return claw_rod(c).radius() == b_.claw_radius;
                       });
    if (grown || solver_.time() + 0.5 * solver_.time_step() >= p_.claws_stop) {
      if (!b_.claws_grown)
        for (std::size_t c : rods) solver_.set_boundary_motion(c, Vec3::Zero(), 0);
      p_.inserting = false;
      p_.stage_start = solver_.time();
      log_blocked_rods();
    }
  }
  run_.check_health(format("inserting the claws, t = %.6g s", solver_.time()));
  double done = 1;
  if (p_.inserting && b_.claws_grown)
    for (std::size_t c : rods) done = std::min(done, claw_rod(c).radius() / b_.claw_radius);
  else if (p_.inserting)
    done = (solver_.time() - p_.stage_start) / (p_.claws_stop - p_.stage_start);
  status(format("claws: %s, %.0f %% of the way", b_.claws_grown ? "growing" : "lowering", 100 * std::min(1.0, done)));
  stage_row(staple_kinetic_energy() / (sc_.weight * sc_.d), largest_net_force() / sc_.weight);
}

Rod& BundleRun::claw_rod(std::size_t boundary) {
  return dynamic_cast<Rod&>(*model_.boundary_contacts()->boundaries()[boundary]);
}

/// Marks, by boundary index, the rods that press a sphere by more than claw_stop_overlap d
/// (decided on the state alone, so that a resumed run decides the same at the same step).
std::vector<char> BundleRun::pressed_rods() const {
  const BoundaryTerm& term = *model_.boundary_contacts();
  const Spheres& s = sys_.spheres;
  std::vector<char> pressed(term.boundaries().size(), 0);
  for (std::size_t c = 0; c < term.candidate_count(); ++c) {
    const std::size_t k = term.candidate_boundary(c);
    const int i = term.candidate_sphere(c);
    if (term.boundaries()[k]->overlap(s.x[i], s.radius[i]) > b_.claw_stop_overlap * 2 * s.radius[i]) pressed[k] = 1;
  }
  return pressed;
}

/// Before a step, each grown rod that presses no sphere too hard grows by claw_speed dt, up to
/// claw_radius.
void BundleRun::grow_claws() {
  const std::vector<char> pressed = pressed_rods();
  for (std::size_t k : roles_.claw_rods()) {
    Rod& rod = claw_rod(k);
    if (!pressed[k]) rod.set_radius(std::min(b_.claw_radius, rod.radius() + b_.claw_speed * solver_.time_step()));
  }
}

/// Stops each rod going down that presses a sphere too hard.
void BundleRun::stop_blocked_rods() {
  const std::vector<char> pressed = pressed_rods();
  const auto& boundaries = model_.boundary_contacts()->boundaries();
  for (std::size_t k = 0; k < pressed.size(); ++k)
    if (pressed[k] && boundaries[k]->velocity.z() < 0) solver_.set_boundary_motion(k, Vec3::Zero(), 0);
}

/// Says which rods are not fully in: lowered ones that stopped above the clearance, grown ones
/// short of their radius.
void BundleRun::log_blocked_rods() {
  std::string stopped;
  int count = 0;
  for (std::size_t k : roles_.claw_rods()) {
    const Rod& rod = claw_rod(k);
    const bool short_of = b_.claws_grown ? rod.radius() < b_.claw_radius : rod.bottom() > b_.claw_clearance + 1e-3 * sc_.d;
    if (short_of)
      stopped += (count++ ? ", " : "") + rod.name() + format(" at %.3g m", b_.claws_grown ? rod.radius() : rod.bottom());
  }
  if (count && b_.claws_grown)
    run_.log.warn(format("claws: %d rods did not reach their radius in %.4g s, held back by staples they pressed by %g d "
                         "(radius): %s",
                         count, b_.claw_growth_limit(), b_.claw_stop_overlap, stopped.c_str()));
  else if (count)
    run_.log.info(format("claws: %d rods stopped above the clearance, each where it pressed a staple it could not "
                         "push aside by %g d: %s",
                         count, b_.claw_stop_overlap, stopped.c_str()));
}

void BundleRun::begin_pull() {
  auto& boundaries = model_.boundary_contacts()->boundaries();
  for (std::size_t k : roles_.side_walls) boundaries[k]->active = false;
  p_.stage = BundleStage::Pull;
  p_.stage_start = solver_.time();
  solver_.set_local_damping(b_.pull_damping);
  const double ramp = b_.pull_ramp_time();
  for (std::size_t k : roles_.claw_a) solver_.set_boundary_motion(k, Vec3(-0.5 * b_.pull_speed, 0, 0), ramp);
  for (std::size_t k : roles_.claw_b) solver_.set_boundary_motion(k, Vec3(0.5 * b_.pull_speed, 0, 0), ramp);
  run_.log.info(format("pull: side walls removed, claws moving apart at %g m/s (reached over strain %g), local "
                       "damping %g, rows every strain %g, up to strain %g",
                       b_.pull_speed, b_.ramp_strain, b_.pull_damping, b_.sample_strain, b_.max_strain));
  p_.next_sample = 0;
  p_.next_snapshot = b_.snapshot_strain;
  p_.watch = b_.failure_watch();
  pull_sample();
}

/// Steps to the next row of the force series and records it; decides failure.
void BundleRun::pull_sample() {
  while (separation() < p_.next_sample * b_.claw_separation) solver_.step();
  const double strain = separation() / b_.claw_separation;
  run_.check_health(format("strain %.4g", strain));
  const double fa = claw_force('A'), fb = claw_force('B'), force = 0.5 * (fb - fa);
  const double friction = roles_.floor_friction(*model_.boundary_contacts(), sc_.k_t), overlap = solver_.last_stats().max_overlap / sc_.d;
  const bool connected = roles_.claws_connected(sys_, model_);
  if (!std::isfinite(force)) throw InvariantError(format("non-finite claw force at strain %.4g", strain));
  force_->add_row({strain, separation(), force, force / sc_.force_unit, fa, fb, friction, connected ? 1.0 : 0.0, overlap,
                   double(solver_.last_stats().active_contacts), solver_.kinetic_energy(), solver_.time()});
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
  if (failed || strain >= b_.max_strain) p_.stage = BundleStage::Done;
}

void BundleRun::finish() {
  if (b_.until_clawed) {
    run_.log.info(format("bundle_test.until = \"clawed\": the run ends with the clawed pile (%ld steps; wall time "
                         "pour %s, claws %s); pull it with --from %s",
                         solver_.steps(), format_duration(p_.wall[0]).c_str(), format_duration(p_.wall[1]).c_str(),
                         run_.path("clawed.state").c_str()));
    return;
  }
  snapshot("bundle_final.png");
  write_pile_state("final.state", separation() / b_.claw_separation);
  out_.write_result(p_,
                    {{"pull_speed_m_s", b_.pull_speed},
                     {"mass_scale", run_.scene.table("solver")->number("mass_scale")},
                     {"steps", double(solver_.steps())}},
                    "");
  run_.log.info(format("%ld steps; wall time pour %s, claws %s, pull %s; outputs in %s", solver_.steps(),
                       format_duration(p_.wall[0]).c_str(), format_duration(p_.wall[1]).c_str(),
                       format_duration(p_.wall[2]).c_str(), run_.out_dir.c_str()));
}

// ---- measurements ------------------------------------------------------------------------

double BundleRun::staple_kinetic_energy() const { return solver_.kinetic_energy() / std::max(1, b_.count); }

/// The largest norm of the net force on one staple (sum over its spheres) [N], and which staple.
double BundleRun::largest_net_force(int* staple) const {
  std::vector<Vec3> net(sys_.particles.size(), Vec3::Zero());
  const std::vector<Vec3>& f = solver_.forces();
  for (std::size_t i = 0; i < f.size(); ++i) net[sys_.spheres.particle[i]] += f[i];
  double largest = 0;
  for (std::size_t p = 0; p < net.size(); ++p)
    if (net[p].norm() > largest) {
      largest = net[p].norm();
      if (staple) *staple = static_cast<int>(p);
    }
  return largest;
}

/// A staple for a diagnosis: its name, centre, net force and speed, the staples and the
/// boundaries it touches.
std::string BundleRun::describe_staple(int staple) const {
  const Spheres& s = sys_.spheres;
  Vec3 centre = Vec3::Zero(), net = Vec3::Zero(), momentum = Vec3::Zero();
  double mass = 0;
  int spheres = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.particle[i] == staple) {
      centre += s.x[i], net += solver_.forces()[i], momentum += s.mass[i] * s.v[i], mass += s.mass[i], ++spheres;
    }
  centre /= std::max(1, spheres);
  std::set<std::string> touching;
  const BoundaryTerm& term = *model_.boundary_contacts();
  for (std::size_t c = 0; c < term.candidate_count(); ++c)
    if (term.history(c).fn > 0 && s.particle[term.candidate_sphere(c)] == staple)
      touching.insert(term.boundaries()[term.candidate_boundary(c)]->name());
  std::set<int> neighbours;
  for (const auto& [i, j] : model_.pairs())
    if ((s.particle[i] == staple) != (s.particle[j] == staple) && (s.x[i] - s.x[j]).norm() < s.radius[i] + s.radius[j])
      neighbours.insert(s.particle[i] == staple ? s.particle[j] : s.particle[i]);
  std::string walls;
  for (const std::string& name : touching) walls += (walls.empty() ? "" : ", ") + name;
  return format("staple '%s' at (%.4g, %.4g, %.4g) m, net force (%.3g, %.3g, %.3g) W, speed %.3g m/s, touching %zu "
                "staples%s",
                sys_.particles[staple].name.c_str(), centre.x(), centre.y(), centre.z(), net.x() / sc_.weight,
                net.y() / sc_.weight, net.z() / sc_.weight, momentum.norm() / mass, neighbours.size(),
                walls.empty() ? "" : (" and " + walls).c_str());
}

/// The x reaction of claw 'A' or 'B': the sum of its rods' contact forces on the spheres [N].
double BundleRun::claw_force(char claw) const {
  double total = 0;
  for (std::size_t k : claw == 'A' ? roles_.claw_a : roles_.claw_b) total += model_.boundary_contacts()->reaction(k).x();
  return total;
}

/// The growth of the claws' separation since the pull started (the stage's start) [m].
double BundleRun::separation() const {
  const double ramp = b_.pull_ramp_time();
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

/// A VTK snapshot, and its picture when `picture` names one.
void BundleRun::snapshot(const std::string& picture) {
  out_.snapshot(p_, solver_.time(), solver_.forces(), picture,
                format("%d staples, %s, t = %.4g s", b_.count, stage_name(p_.stage), solver_.time()));
}

/// The pile: spheres, contacts and boundaries, and the progress, for pulling it again (--from,
/// after a settling stage) and for analysis (listed in bundle_states.csv).
void BundleRun::write_pile_state(const std::string& file, double strain) {
  out_.write_pile_state(p_, *states_, file, strain, solver_.time());
}

void BundleRun::open_tables() {
  force_ = std::make_unique<CsvTable>(run_.path("bundle_force.csv"), force_columns(), CsvWrite::Streamed);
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
  // The state holds the failure watch's progress; its criterion is the scene's.
  p_.watch = b_.failure_watch(p_.watch);
  if (resume) {
    force_ = std::make_unique<CsvTable>(CsvTable::continued(run_.path("bundle_force.csv"), force_columns(), p_.force_rows));
    stages_ = std::make_unique<CsvTable>(CsvTable::continued(run_.path("bundle_stages.csv"), kStageColumns, p_.stage_rows));
    states_ = std::make_unique<CsvTable>(CsvTable::continued(run_.path(kBundleStatesTable), kStateColumns, p_.state_rows));
    out_.vtk.restore(p_.snapshots);
    run_.log.info(format("resumed in the %s stage at t = %.6g s (%ld steps)", stage_name(p_.stage), solver_.time(),
                         solver_.steps()));
    return;
  }
  open_tables();
  // The tables and wall times are this run's: the stages that made the pile are in its own run's.
  p_.restart_outputs();
  run_.log.info(format("from the pile state %s, written after the %s stage", path.c_str(), stage_name(p_.stage)));
  if (p_.stage == BundleStage::Pour) begin_claws();
  else if (p_.stage == BundleStage::Claws) begin_pull();
  else throw InputError("state file " + path + ": not a pile state (written in the " + stage_name(p_.stage) + " stage)");
}

}  // namespace

int run_bundle_stages(RunSetup& run, const BundleSpec& spec) {
  TANGLE_CHECK(run.solver, "the bundle stages run on the explicit path");
  BundleRun bundle(run, spec);
  return bundle.execute();
}

}  // namespace tangle
