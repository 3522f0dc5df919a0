// `tangle run` and `tangle sweep` as a user calls them, through the binary: every example scene
// runs and writes finite outputs and VTK files a parser reads back; a run stopped by the overlap
// limit exits with code 1 where the closed form of its overlap says; a sweep resolves its
// parameter aliases and keeps a failed case with its reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/sweep.hpp"
#include "protocols/scene.hpp"
#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "tests/app/pair_reference.hpp"
#include "tests/file_text.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;
using test::read_text;

std::string fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tangle_cmd_" + name);
  fs::remove_all(dir);
  return dir.string();
}

/// Runs the tangle binary with `args`; its console goes to `console`. Returns the exit code.
int tangle(const std::vector<std::string>& args, const std::string& console) {
  std::vector<std::string> argv = {TANGLE_EXECUTABLE};
  argv.insert(argv.end(), args.begin(), args.end());
  return wait_process(start_process(argv, console), 600).exit_code;
}

/// The value of attribute `name` in the first tag `<tag ...>` of `xml` at or after `from`.
std::string attribute(const std::string& xml, const std::string& tag, const std::string& name, std::size_t from = 0) {
  const std::size_t start = xml.find("<" + tag + " ", from);
  if (start == std::string::npos) return "";
  const std::size_t end = xml.find('>', start);
  const std::size_t at = xml.find(" " + name + "=\"", start);
  if (at == std::string::npos || at > end) return "";
  const std::size_t value = at + name.size() + 3;
  return xml.substr(value, xml.find('"', value) - value);
}

/// The numbers between the end of the first `<DataArray ... Name="name"` (or the first DataArray
/// when name is empty) after the start of element `section` and its `</DataArray>`.
std::vector<double> data_array(const std::string& xml, const std::string& section, const std::string& name) {
  std::size_t at = std::min(xml.find("<" + section + ">"), xml.find("<" + section + " "));
  if (at == std::string::npos) return {};
  at = name.empty() ? xml.find("<DataArray", at) : xml.find("Name=\"" + name + "\"", at);
  if (at == std::string::npos) return {};
  const std::size_t begin = xml.find('>', at) + 1, end = xml.find("</DataArray>", begin);
  std::istringstream in(xml.substr(begin, end - begin));
  std::vector<double> values;
  for (double v; in >> v;) values.push_back(v);
  return values;
}

/// A VTK PolyData file of spheres and bonds, as a minimal XML reader sees it: every array of the
/// size its piece declares, every number finite, radii positive, bonds between listed points.
void expect_readable_polydata(const std::string& path) {
  SCOPED_TRACE(path);
  const std::string xml = read_text(path);
  ASSERT_EQ(xml.rfind("<?xml", 0), 0u);
  EXPECT_EQ(attribute(xml, "VTKFile", "type"), "PolyData");
  const std::size_t points = std::stoul(attribute(xml, "Piece", "NumberOfPoints"));
  const std::size_t lines = std::stoul(attribute(xml, "Piece", "NumberOfLines"));
  ASSERT_GT(points, 0u);
  const std::vector<double> x = data_array(xml, "Points", ""), radius = data_array(xml, "PointData", "radius");
  const std::vector<double> velocity = data_array(xml, "PointData", "velocity");
  const std::vector<double> bonds = data_array(xml, "Lines", "connectivity");
  ASSERT_EQ(x.size(), 3 * points);
  ASSERT_EQ(velocity.size(), 3 * points);
  ASSERT_EQ(radius.size(), points);
  ASSERT_EQ(bonds.size(), 2 * lines);
  for (double v : x) EXPECT_TRUE(std::isfinite(v));
  for (double v : velocity) EXPECT_TRUE(std::isfinite(v));
  for (double r : radius) EXPECT_GT(r, 0);
  for (double i : bonds) EXPECT_TRUE(i >= 0 && i < double(points) && i == std::floor(i)) << i;
  EXPECT_NE(xml.find("</VTKFile>"), std::string::npos);
}

// Each scene of configs/examples, shortened to 5e-5 s: the run succeeds and writes its log, the
// resolved scene, a dynamics series that ends at the duration with every value finite, and VTK
// snapshots listed in the collection and readable. Those that start in free fall (no contact
// in so short a time) gain kinetic energy as t^2, the energy of a uniform acceleration from rest.
TEST(RunCommand, EveryExampleSceneRunsAndWritesFiniteReadableOutputs) {
  const double duration = 5e-5;
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(TANGLE_SOURCE_DIR) / "configs" / "examples")) {
    const std::string scene = entry.path().string(), stem = entry.path().stem().string();
    SCOPED_TRACE(stem);
    ++scenes;
    const std::string out = fresh("example_" + stem);
    ASSERT_EQ(tangle({"run", scene, "--out", out, "--set", "solver.duration=" + std::to_string(duration), "--set",
                      "output.plots=false", "--set", "output.snapshots=2"},
                     out + ".console"),
              0)
        << read_text(out + ".console");
    EXPECT_EQ(load_scene_file(out + "/scene.resolved.toml").table("solver")->number("duration"), duration);
    // "dynamics: N steps over ..." in the log; the run's rows take whole steps each.
    const std::string log = read_text(out + "/run.log");
    const std::size_t at = log.find("dynamics: ");
    ASSERT_NE(at, std::string::npos) << log;
    const long steps = std::stol(log.substr(at + 10));
    const CsvRows series = read_csv(out + "/dynamics.csv");
    ASSERT_GT(series.rows.size(), 10u);
    for (std::size_t r = 0; r < series.rows.size(); ++r)
      for (const std::string& c : series.columns) EXPECT_TRUE(std::isfinite(series.number(r, c))) << r << " " << c;
    const double end = series.number(series.rows.size() - 1, "time_s"), rows = double(series.rows.size() - 1);
    EXPECT_NEAR(end, duration, 0.5 * rows * end / double(steps)) << "each row within half a step of its share";
    const bool falls_freely = stem == "shapes_on_floor" || stem == "staples_in_box";
    if (falls_freely) {
      const double rate = series.number(series.rows.size() - 1, "kinetic_energy_J") / (end * end);
      for (std::size_t r = 1; r < series.rows.size(); ++r) {
        EXPECT_EQ(series.number(r, "active_contacts"), 0.0) << r;
        const double t = series.number(r, "time_s");
        EXPECT_NEAR(series.number(r, "kinetic_energy_J") / (t * t), rate, 1e-9 * rate) << r;
      }
    }
    const std::string pvd = read_text(out + "/state.pvd");
    int snapshots = 0;
    for (std::size_t at = pvd.find("<DataSet "); at != std::string::npos; at = pvd.find("<DataSet ", at + 1)) {
      expect_readable_polydata(out + "/" + attribute(pvd, "DataSet", "file", at));
      ++snapshots;
    }
    EXPECT_EQ(snapshots, 3);
  }
  EXPECT_EQ(scenes, 3);
}

// A rod lying on a floor is pressed into it at a prescribed 0.1 m/s: its overlap is v t. The run
// must stop at the first row where v t exceeds solver.max_overlap d, with exit code 1 and a
// diagnosis naming the limit, keeping the rows before it, each at v t and within the limit.
TEST(RunCommand, OverlapLimitStopsTheRunWithExitCodeOneAtTheClosedFormTime) {
  const double d = 0.45e-3, v = 0.1, limit = 0.01;
  const std::string scene = fresh("pressed_rod") + ".toml";
  std::ofstream(scene) << "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
                          "[shapes.pin]\nkind = \"rod\"\nlength = 2e-3\nsphere_diameter = 0.45e-3\n"
                          "section = \"circle\"\nwire_diameter = 0.45e-3\n"
                          "[[particles]]\nname = \"pin\"\nshape = \"pin\"\nposition = [0.0, 0.0, 0.225e-3]\n"
                          "[[groups]]\nname = \"press\"\nmotion = \"velocity\"\nvelocity = [0.0, 0.0, -0.1]\n"
                          "[[walls]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"
                          "[solver]\nduration = 1e-4\n[output]\nvtk = false\nplots = false\n";
  const std::string full = fresh("pressed_rod_full"), stopped = fresh("pressed_rod_stopped");
  ASSERT_EQ(tangle({"run", scene, "--out", full}, full + ".console"), 0) << read_text(full + ".console");
  ASSERT_EQ(tangle({"run", scene, "--out", stopped, "--set", "solver.max_overlap=" + std::to_string(limit)},
                   stopped + ".console"),
            1);
  const std::string console = read_text(stopped + ".console");
  EXPECT_NE(console.find("exceeds solver.max_overlap = 0.01 d"), std::string::npos) << console;
  const CsvRows all = read_csv(full + "/dynamics.csv"), kept = read_csv(stopped + "/dynamics.csv");
  ASSERT_GT(all.rows.size(), kept.rows.size());
  ASSERT_GT(kept.rows.size(), 2u);
  for (std::size_t r = 0; r < all.rows.size(); ++r) {
    const double t = all.number(r, "time_s"), overlap = all.number(r, "max_overlap_m");
    EXPECT_NEAR(overlap, v * t, 1e-9 * d) << r;
    if (r < kept.rows.size()) {
      EXPECT_EQ(kept.number(r, "time_s"), t) << r;
      EXPECT_LE(overlap, limit * d) << r;
    } else if (r == kept.rows.size()) {
      EXPECT_GT(overlap, limit * d) << "the first row past the limit stops the run";
    }
  }
}

// A sweep of the pair test on the quasi-static path over the aliases theta, mu and rate and the
// scene key solver.max_overlap: each case's resolved scene holds the keys the aliases name, the
// strengths of the cases that ran are the recorded ones for their angle, and the case whose
// overlap limit its latch exceeds is kept as failed with its reason, and marked failed in the
// plotted table. The sweep exits with 1.
TEST(SweepCommand, AliasesResolveAndAFailedCaseIsKeptWithItsReason) {
  SweepRequest r;
  r.scene_file = std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml";
  r.params = {"theta=90,60", "mu=0", "rate=0.04", "solver.max_overlap=0.5,0.001"};
  r.sets = {"solver.kind=\"quasistatic\"", "output.vtk=false", "output.plots=false"};
  r.out_dir = fresh("sweep_pair");
  r.jobs = 2;
  r.executable = TANGLE_EXECUTABLE;
  EXPECT_EQ(run_sweep(r), 1) << "the cases at max_overlap 0.001 fail";
  const CsvRows rows = read_csv(r.out_dir + "/sweep_summary.csv");
  ASSERT_EQ(rows.rows.size(), 4u);
  for (std::size_t k = 0; k < rows.rows.size(); ++k) {
    auto cell = [&](const char* column) { return rows.rows[k][rows.column(column)]; };
    SCOPED_TRACE(cell("theta") + " " + cell("solver.max_overlap"));
    EXPECT_EQ(cell("mu") + " " + cell("rate"), "0 0.04");
    const std::string resolved = read_text(cell("folder") + "/scene.resolved.toml");
    EXPECT_NE(resolved.find("theta = " + cell("theta") + ".0"), std::string::npos);
    EXPECT_NE(resolved.find("friction = 0.0"), std::string::npos);
    EXPECT_NE(resolved.find("pull_speed = 0.04"), std::string::npos);
    if (cell("solver.max_overlap") == "0.5") {
      EXPECT_EQ(cell("status"), "ok");
      const test::ReferenceCase recorded = test::recorded_case("quasistatic", "newton", cell("theta"), "0");
      EXPECT_NEAR(rows.number(k, "strength_N") / recorded.strength, 1.0, 1e-3);
    } else {
      EXPECT_EQ(cell("status"), "failed");
      EXPECT_NE(cell("reason").find("exceeds solver.max_overlap"), std::string::npos) << cell("reason");
      EXPECT_TRUE(std::isnan(rows.number(k, "strength_N")));
    }
  }
  const CsvRows pivot = read_csv(r.out_dir + "/sweep_strength.csv");
  const int ok = pivot.column("strength_over_El2 mu=0 rate=0.04 solver.max_overlap=0.5");
  const int failed = pivot.column("strength_over_El2 mu=0 rate=0.04 solver.max_overlap=0.001");
  ASSERT_TRUE(ok >= 0 && failed >= 0);
  ASSERT_EQ(pivot.rows.size(), 2u);
  for (std::size_t k = 0; k < rows.rows.size(); ++k) {
    const std::size_t at = rows.rows[k][rows.column("theta")] == pivot.rows[0][0] ? 0 : 1;
    if (rows.rows[k][rows.column("status")] == "ok")
      EXPECT_EQ(pivot.rows[at][ok], rows.rows[k][rows.column("strength_over_El2")]);
    else
      EXPECT_EQ(pivot.rows[at][failed], "failed");
  }
}

}  // namespace
}  // namespace tangle
