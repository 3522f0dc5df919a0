#include "protocols/solution_path.hpp"

#include <cmath>

#include "protocols/run_setup.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"

namespace tangle {
namespace {

class ExplicitPath : public SolutionPath {
 public:
  ExplicitPath(RunSetup& run, double sample) : run_(run), s_(*run.solver), load_(*run.load) {
    steps_per_sample_ = std::max(1L, std::lround(sample / (load_.rate * s_.time_step())));
  }
  double advance() override {
    for (long k = 0; k < steps_per_sample_; ++k) s_.step();
    return load_.rate * ramp_integral(s_.time(), load_.ramp_time);
  }
  Vec3 reaction(const std::string& g) const override { return s_.reaction(g); }
  const std::vector<Vec3>& forces() const override { return s_.forces(); }
  double max_overlap() const override { return s_.last_stats().max_overlap; }
  double snapshot_time() const override { return s_.time(); }
  std::vector<std::string> series_columns() const override { return {"kinetic_energy_J", "time_s"}; }
  std::vector<double> series_values() const override { return {s_.kinetic_energy(), s_.time()}; }
  std::vector<std::string> summary_columns() const override { return {"mass_scale", "steps", "time_step_s"}; }
  std::vector<double> summary_values() const override {
    return {run_.scene.table("solver")->number("mass_scale"), double(s_.steps()), s_.time_step()};
  }
  std::string start_text() const override {
    return "explicit, dt = " + format("%.4g", s_.time_step()) + " s, " + std::to_string(steps_per_sample_) +
           " steps per sample";
  }
  std::string end_text() const override { return std::to_string(s_.steps()) + " steps"; }

 private:
  RunSetup& run_;
  ExplicitSolver& s_;
  LoadParameter load_;
  long steps_per_sample_ = 1;
};

class QuasiStaticPath : public SolutionPath {
 public:
  explicit QuasiStaticPath(RunSetup& run)
      : run_(run),
        s_(*run.quasistatic),
        l_(run.load->length),
        table_(run.path("increments.csv"), increment_columns(s_.options().cross_check)) {}
  double advance() override {
    const IncrementRecord& r = s_.advance();
    const QuasiStaticSummary& sum = s_.summary();
    // The first few of each event are logged; increments.csv has them all.
    const long shown = 5;
    if (!r.friction_settled && sum.unsettled <= shown)
      run_.log.warn("u/l = " + format("%.5g", r.load / l_) + ": the friction lag did not settle at the smallest increment "
                    "(accepted; see friction_settled in increments.csv)" +
                    (sum.unsettled == shown ? std::string("; further ones are not logged") : std::string()));
    if (r.stability == Stability::Unstable && sum.unstable <= shown)
      run_.log.warn("u/l = " + format("%.5g", r.load / l_) + ": accepted a marginally unstable equilibrium (no lower "
                    "energy along its negative curvature; stable = 0 in increments.csv)" +
                    (sum.unstable == shown ? std::string("; further ones are not logged") : std::string()));
    if (r.snap && sum.snaps <= shown)
      run_.log.info("limit point at u/l = " + format("%.5g", (r.load - r.increment) / l_) + ": snap to the next stable "
                    "equilibrium, energy released " + format("%.4g", r.energy_released) + " J" +
                    (sum.snaps == shown ? std::string("; further ones are not logged (see snap in increments.csv)")
                                        : std::string()));
    return r.load;
  }
  void after_row(bool at_peak) override {
    const IncrementRecord& r = s_.last();
    if (r.index > 0 && r.index != last_written_) {
      last_written_ = r.index;
      const double force = s_.load_force();
      std::vector<double> row = {double(r.index), r.load, r.load / l_, r.increment / l_, force, r.energy,
                                 double(r.iterations), double(r.chord_steps), double(r.linear_solves), double(r.shifts),
                                 double(r.friction_iterations), double(r.solves), double(r.rebuilds), double(r.attempts),
                                 r.residual, r.stability == Stability::Stable ? 1.0 : 0.0, double(r.stick), double(r.slip),
                                 r.snap ? 1.0 : 0.0, r.friction_settled ? 1.0 : 0.0, r.energy_released, r.max_motion,
                                 r.max_slide, r.wall_seconds, double(r.retry_iterations)};
      for (int n : r.retries) row.push_back(double(n));
      if (s_.options().cross_check) {
        // reached: 1 compared, 0 the other solver found no equilibrium there, -1 not compared (a snap)
        row.push_back(r.cross_checked ? 1.0 : r.cross_check_missed ? 0.0 : -1.0);
        row.push_back(r.cross_checked ? r.cross_check_force : 0.0);
      }
      table_.add_row(row);
      if (r.index % 50 == 0) table_.flush();
    }
    if (at_peak) write_contacts();
  }
  void flush() override { table_.flush(); }
  Vec3 reaction(const std::string& g) const override { return s_.reaction(g); }
  const std::vector<Vec3>& forces() const override { return s_.forces(); }
  double max_overlap() const override { return s_.max_overlap(); }
  double snapshot_time() const override { return s_.load(); }
  std::vector<std::string> series_columns() const override {
    return {"increment", "energy_J", "iterations", "stick", "slip"};
  }
  std::vector<double> series_values() const override {
    const IncrementRecord& r = s_.last();
    return {double(r.index), r.energy, double(r.iterations), double(r.stick), double(r.slip)};
  }
  std::vector<std::string> summary_columns() const override {
    std::vector<std::string> c;
    for (const auto& [name, value] : s_.summary().columns(s_.options().cross_check)) c.push_back(name);
    return c;
  }
  std::vector<double> summary_values() const override {
    std::vector<double> v;
    for (const auto& [name, value] : s_.summary().columns(s_.options().cross_check)) v.push_back(value);
    return v;
  }
  std::string start_text() const override {
    return std::string("quasi-static (") +
           (s_.options().nonlinear == QuasiStaticOptions::Nonlinear::Kinsol ? "kinsol" : "newton") +
           "), first increment u/l = " + format("%g", s_.options().increment / l_);
  }
  std::string end_text() const override {
    return s_.summary().brief_report(s_.options().nonlinear == QuasiStaticOptions::Nonlinear::Kinsol,
                                     s_.options().cross_check);
  }

 private:
  static std::vector<std::string> increment_columns(bool cross_check) {
    std::vector<std::string> c = {"increment", "u_m", "u_over_l", "du_over_l", "force_N", "energy_J", "iterations",
                                  "chord_steps", "linear_solves", "shifts", "friction_iterations", "solves", "rebuilds", "attempts",
                                  "residual", "stable", "stick", "slip", "snap", "friction_settled",
                                  "energy_released_J", "max_motion_m", "max_slide_m", "wall_time_s",
                                  "retry_iterations"};
    for (std::size_t k = 0; k < kRetryCauses; ++k) c.push_back(std::string("retries_") + retry_name(static_cast<Retry>(k)));
    if (cross_check) c.insert(c.end(), {"cross_check_reached", "cross_check_force_N"});
    return c;
  }
  /// The contacts of the peak state with their stick/slip state: contacts_at_peak.csv.
  void write_contacts() {
    const System& sys = run_.built.system;
    const PairList& pairs = run_.model->pairs();
    const ContactHistory& history = run_.model->sphere_contacts()->history();
    const std::vector<ContactState> st = s_.contact_states();
    CsvTable t(run_.path("contacts_at_peak.csv"),
               {"sphere_a", "sphere_b", "particle_a", "particle_b", "overlap_m", "normal_force_N", "spring_m", "state"});
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (st[k] == ContactState::Open) continue;
      const int a = pairs[k].first, b = pairs[k].second;
      t.add_row({double(a), double(b), double(sys.spheres.particle[a]), double(sys.spheres.particle[b]),
                 sphere_overlap(sys.spheres.x[a], sys.spheres.radius[a], sys.spheres.x[b], sys.spheres.radius[b]),
                 history.fn[k], history.xi[k].norm(), double(static_cast<int>(st[k]))});
    }
    t.flush();
  }

  RunSetup& run_;
  QuasiStaticSolver& s_;
  double l_;
  CsvTable table_;
  int last_written_ = 0;
};

}  // namespace

std::unique_ptr<SolutionPath> make_solution_path(RunSetup& run, double sample) {
  if (run.quasistatic) return std::make_unique<QuasiStaticPath>(run);
  return std::make_unique<ExplicitPath>(run, sample);
}

}  // namespace tangle
