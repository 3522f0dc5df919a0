#include "cli/lammps.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "protocols/lammps_export.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"
#include "src/io/plot.hpp"
#include "src/io/run_log.hpp"
#include "src/scene/default_scene.hpp"

namespace tangle {
namespace {

/// The two series of one comparison: tangle's rows and the LAMMPS series at the same abscissae.
struct Compared {
  std::string x_name, y_name;  ///< columns of both series
  std::string tangle_file, lammps_file;
  const char* figure;  ///< what the largest y is called
};

/// y of the series at x, linear between its rows; NaN outside them.
double interpolated(const LammpsSeries& s, int xc, int yc, double x) {
  for (std::size_t k = 1; k < s.rows.size(); ++k) {
    const double x0 = s.rows[k - 1][xc], x1 = s.rows[k][xc];
    if ((x - x0) * (x - x1) <= 0 && x1 != x0) {
      const double w = (x - x0) / (x1 - x0);
      return (1 - w) * s.rows[k - 1][yc] + w * s.rows[k][yc];
    }
  }
  return std::nan("");
}

}  // namespace

int run_export_lammps(const ExportLammpsRequest& r) {
  const SceneSpec scene = r.scene_file.empty() ? load_scene_text(default_scene_text(), "<default>", r.sets)
                                               : load_scene_file(r.scene_file, r.sets);
  const LammpsDeck deck = export_lammps(scene, r.out_dir, r.pile_state);
  std::cout << "tangle: scene '" << scene.name << "' written as a LAMMPS deck in " << r.out_dir
            << " (tangle.data, in.tangle" << (deck.pile.empty() ? "" : ", " + std::string(kLammpsPileFile))
            << "): " << deck.steps << " steps of " << number_text(deck.time_step)
            << " s, a row every " << deck.sample_every << " steps\n";
  for (const std::string& note : deck.notes) std::cout << "note: " << note << "\n";
  std::cout << "run it there: lmp -in in.tangle (LAMMPS with the BPM and GRANULAR packages)\n";
  return 0;
}

int run_compare_lammps(const CompareLammpsRequest& r) {
  const auto run_has = [&](const char* file) { return std::filesystem::exists(r.run_dir + "/" + file); };
  const Compared c =
      run_has("pair_force.csv")     ? Compared{"u_m", "force_N", "pair_force.csv", kLammpsPairSeries, "strength"}
      : run_has("bundle_force.csv") ? Compared{"strain", "force_N", "bundle_force.csv", kLammpsBundleSeries, "strength"}
                                    : Compared{"time_s", "kinetic_energy_J", "dynamics.csv", kLammpsDynamicsSeries,
                                               "largest kinetic energy"};
  const std::string out = r.out_dir.empty() ? r.lammps_dir : r.out_dir;
  const CsvRows ours = read_csv(r.run_dir + "/" + c.tangle_file);
  const LammpsSeries theirs = read_lammps_series(r.lammps_dir + "/" + c.lammps_file);
  const int xc = theirs.column(c.x_name), yc = theirs.column(c.y_name);
  if (xc < 0 || yc < 0 || ours.column(c.x_name) < 0 || ours.column(c.y_name) < 0)
    throw InputError(r.lammps_dir + "/" + c.lammps_file + " and " + r.run_dir + "/" + c.tangle_file +
                     ": both need the columns " + c.x_name + " and " + c.y_name);
  CsvTable table(out + "/compare_lammps.csv", {c.x_name, c.y_name + "_tangle", c.y_name + "_lammps"});
  double ours_max = -HUGE_VAL, theirs_max = -HUGE_VAL;
  for (std::size_t k = 0; k < ours.rows.size(); ++k) {
    const double x = ours.number(k, c.x_name), y = ours.number(k, c.y_name);
    const double other = interpolated(theirs, xc, yc, x);
    if (!std::isfinite(other)) continue;  // beyond the LAMMPS run
    table.add_row({x, y, other});
    ours_max = std::max(ours_max, y);
    theirs_max = std::max(theirs_max, other);
  }
  if (table.rows() == 0)
    throw InputError(r.lammps_dir + "/" + c.lammps_file + ": its " + c.x_name + " never overlaps tangle's run");
  table.flush();
  RunLog log(out + "/compare_lammps.log");
  draw_plot_logged({table.path(), out + "/compare_lammps.png", c.x_name,
                    {c.y_name + "_tangle", c.y_name + "_lammps"}, "tangle and LAMMPS", c.x_name, c.y_name},
                   log);
  log.info(format("%s over the common range: tangle %.6g, LAMMPS %.6g (difference %.3g %%); %zu rows in %s",
                  c.figure, ours_max, theirs_max, 100 * (theirs_max / ours_max - 1), table.rows(),
                  table.path().c_str()));
  return 0;
}

}  // namespace tangle
