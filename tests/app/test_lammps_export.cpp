// The LAMMPS deck of a scene: its data file and input script parsed back, every mapped
// coefficient checked against a value computed here from the scene's material, wire and
// contact keys; refusals named by key; the reader of the series a deck writes; and, when CMake
// found a LAMMPS (label long), the deck run against tangle's explicit path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/lammps.hpp"
#include "protocols/lammps_export.hpp"
#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "src/scene/default_scene.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

constexpr double kE = 200e9, kNu = 0.3, kRho = 7850, kWidth = 0.48e-3, kThickness = 0.43e-3, kD = 0.45e-3;

SceneSpec pair_scene(const std::vector<std::string>& sets = {}) {
  return load_scene_text(default_scene_text(), "<default>", sets);
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

/// The lines of a text starting with `prefix`.
std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> found;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) found.push_back(line);
  return found;
}

/// The data file read back: atoms (type, diameter, density, x) and bonds (type, i, j), 0-based.
struct DataFile {
  struct Atom {
    int molecule, type;
    double diameter, density;
    Vec3 x;
  };
  struct BondRow {
    int type, i, j;
  };
  std::map<std::string, long> counts;
  std::vector<Atom> atoms;
  std::vector<BondRow> bonds;

  explicit DataFile(const std::string& text) {
    std::istringstream in(text);
    std::string line, section;
    while (std::getline(in, line)) {
      const std::vector<std::string> w = words(line);
      if (w.empty()) continue;
      if (w[0] == "Atoms" || w[0] == "Bonds") {
        section = w[0];
        continue;
      }
      if (section.empty() && w.size() >= 2 && std::isdigit(static_cast<unsigned char>(w[0][0])) &&
          !std::isdigit(static_cast<unsigned char>(w[1][0])) && w[1] != "-")
        counts[w.size() == 2 ? w[1] : w[1] + " " + w[2]] = std::stol(w[0]);
      if (section == "Atoms")
        atoms.push_back({std::stoi(w[1]), std::stoi(w[2]), std::stod(w[3]), std::stod(w[4]),
                         Vec3(std::stod(w[5]), std::stod(w[6]), std::stod(w[7]))});
      if (section == "Bonds") bonds.push_back({std::stoi(w[1]), std::stoi(w[2]) - 1, std::stoi(w[3]) - 1});
    }
  }
};

// The default pair scene: the counts of atoms, bonds and types; every bond's k_r, k_s, k_t and
// k_b against E A / s, G A / s, G J / s and E I1 / s of the rectangular wire (s the bond's length
// in the data file); every sphere's mass from the wire it carries,
// times the mass scale; the Hertz k_n = K_n / (2 R_eff); the clamps' speeds; and the run's
// length from the pull.
TEST(LammpsExport, PairSceneCoefficientsAreTheSceneKeysMapped) {
  const SceneSpec scene = pair_scene();
  const LammpsDeck deck = lammps_deck(scene);
  const DataFile data(deck.data);
  EXPECT_EQ(data.counts.at("atoms"), 165);
  EXPECT_EQ(data.counts.at("bonds"), 162);
  EXPECT_EQ(data.counts.at("atom types"), 1);
  ASSERT_EQ(data.atoms.size(), 165u);
  ASSERT_EQ(data.bonds.size(), 162u);

  std::map<int, std::vector<double>> coefficients;
  for (const std::string& line : lines_starting(deck.input, "bond_coeff ")) {
    const std::vector<std::string> w = words(line);
    ASSERT_EQ(w.size(), 14u) << line;
    coefficients[std::stoi(w[1])] = {std::stod(w[2]), std::stod(w[3]), std::stod(w[4]), std::stod(w[5])};
    for (std::size_t k = 10; k < 14; ++k) EXPECT_EQ(std::stod(w[k]), 0.0) << "undamped: " << line;
  }
  const double A = kWidth * kThickness, G = kE / (2 * (1 + kNu));
  const double I1 = kWidth * std::pow(kThickness, 3) / 12;
  // Saint-Venant's torsion constant by the approximation design.md states (within 0.5 % of the
  // series for this nearly square section): a c^3 (1/3 - 0.21 (c/a)(1 - (c/a)^4 / 12)).
  const double a = kWidth, c = kThickness;
  const double J = a * c * c * c * (1.0 / 3 - 0.21 * (c / a) * (1 - std::pow(c / a, 4) / 12));
  for (const DataFile::BondRow& b : data.bonds) {
    const double s = (data.atoms[b.j].x - data.atoms[b.i].x).norm();
    const std::vector<double>& k = coefficients.at(b.type);
    EXPECT_NEAR(k[0] / (kE * A / s), 1, 1e-9);
    EXPECT_NEAR(k[1] / (G * A / s), 1, 1e-9);
    EXPECT_NEAR(k[2] / (G * J / s), 1, 1e-9);
    EXPECT_NEAR(k[3] / (kE * I1 / s), 1, 1e-9);
  }
  // A sphere inside a chain carries half of each of its two bonds' wire.
  const double mass_scale = 100;
  const DataFile::Atom& middle = data.atoms[10];
  const double tributary = 0.5 * ((data.atoms[10].x - data.atoms[9].x).norm() + (data.atoms[11].x - data.atoms[10].x).norm());
  EXPECT_NEAR(middle.diameter, kD, 1e-15);
  EXPECT_NEAR(middle.density * M_PI * std::pow(kD, 3) / 6 / (kRho * A * tributary * mass_scale), 1, 1e-9);

  const std::vector<std::string> pair = words(lines_starting(deck.input, "pair_coeff ").at(0));
  EXPECT_EQ(pair[3], "hertz");
  EXPECT_NEAR(std::stod(pair[4]) / (1e5 / (2 * (kD / 4))), 1, 1e-12) << "R_eff = r / 2 for equal spheres";
  EXPECT_EQ(pair[5], "0.5");  // restitution
  EXPECT_EQ(pair[9], "linear_history");
  EXPECT_NEAR(std::stod(pair[10]) / (2.0 / 7.0 * 1e5), 1, 1e-12);
  EXPECT_EQ(pair[12], "0.3");

  const std::vector<std::string> vx = words(lines_starting(deck.input, "variable vx_clamp_C ").at(0));
  EXPECT_EQ(vx[3].substr(0, 6), "\"0.05*") << "the pull speed of clamp C";
  EXPECT_EQ(words(lines_starting(deck.input, "variable vx_clamp_A ").at(0))[3].substr(0, 7), "\"-0.05*");
  EXPECT_EQ(lines_starting(deck.input, "group clamp_A id ").size(), 1u);
  // The pull to max_extension = 1 at 0.05 m/s per clamp after a ramp of 0.01 l.
  const double l = 12.27e-3, ramp = 0.01 * l / 0.05;
  EXPECT_NEAR(deck.steps * deck.time_step, ramp + l / 0.1, 2 * deck.time_step);
  EXPECT_EQ(lines_starting(deck.input, "run ").at(0), "run " + std::to_string(deck.steps));
  EXPECT_EQ(lines_starting(deck.input, "timestep ").size(), 1u);
}

// Walls and rods of an example scene: an axis-aligned floor is `fix wall/gran` with the plane's
// k_n = K_n / (2 r) (a plane as a sphere of infinite radius), a rod a cylinder region with
// R_eff = r R / (r + R); gravity as the scene gives it.
TEST(LammpsExport, WallsRodsAndGravityOfAnExampleScene) {
  // Its theta = 60 staples' elbow spheres overlap as built: exported without self-contact.
  const SceneSpec scene = load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/examples/staples_in_box.toml",
                                          {"contact.self_contact=false"});
  const LammpsDeck deck = lammps_deck(scene);
  const std::vector<std::string> walls = lines_starting(deck.input, "fix wall_");
  ASSERT_FALSE(walls.empty());
  const double K_n = scene.table("contact")->number("normal_stiffness");
  bool floor = false;
  for (const std::string& line : walls) {
    const std::vector<std::string> w = words(line);
    if (line.find("zplane") == std::string::npos) continue;
    floor = true;
    EXPECT_EQ(w[4], "granular");
    EXPECT_NEAR(std::stod(w[6]) / (K_n / (2 * 0.5 * kD)), 1, 1e-12) << line;
  }
  EXPECT_TRUE(floor) << deck.input;
  const std::vector<std::string> rods = lines_starting(deck.input, "fix rod_");
  ASSERT_FALSE(rods.empty());
  const ValueTable& rod = scene.entries("rods").at(0);
  const double R = rod.number("radius"), r = 0.5 * kD, r_eff = r * R / (r + R);
  EXPECT_NEAR(std::stod(words(rods[0])[6]) / (K_n / (2 * r_eff)), 1, 1e-12) << rods[0];
  const std::vector<std::string> gravity = words(lines_starting(deck.input, "fix gravity ").at(0));
  EXPECT_NEAR(std::stod(gravity[4]), scene.table("gravity")->vec("acceleration").norm(), 1e-12);
}

// What LAMMPS cannot express is refused with the key that asks for it.
TEST(LammpsExport, FeaturesLammpsCannotExpressAreRefusedByKey) {
  auto refused = [](const SceneSpec& scene, const std::string& key) {
    try {
      lammps_deck(scene);
      ADD_FAILURE() << "exported: " << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused(pair_scene({"shapes.staple.yield_stress=5e8"}), "shapes.staple.yield_stress");
  refused(pair_scene({"solver.local_damping=0.1"}), "solver.local_damping");
  refused(pair_scene({"shapes.staple.theta=20"}), "contact.self_contact");  // elbow spheres overlap as built
  refused(load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/bundle.toml"), "bundle_test");
  // Without self-contact the closed staple is exported, every same-particle pair excluded.
  const LammpsDeck deck = lammps_deck(pair_scene({"shapes.staple.theta=20", "contact.self_contact=false"}));
  EXPECT_NE(deck.input.find("neigh_modify every 1 delay 0 check yes exclude molecule/intra all"), std::string::npos);
}

// The reader of a deck's series and the comparison with tangle's run: a LAMMPS series made
// here from a tangle pull with every force 2 % higher reads back as a strength 2 % higher.
TEST(LammpsExport, ComparisonReadsTheSeriesAndReportsTheDifference) {
  const std::string run = (fs::temp_directory_path() / "tangle_lammps_compare_run").string();
  const std::string lmp = (fs::temp_directory_path() / "tangle_lammps_compare_lmp").string();
  fs::remove_all(run);
  fs::remove_all(lmp);
  fs::create_directories(lmp);
  ASSERT_EQ(run_job(pair_scene({"output.vtk=false", "output.plots=false", "pair_test.max_extension=0.12"}), run), 0);
  const CsvRows ours = read_csv(run + "/pair_force.csv");
  {
    std::ofstream out(lmp + "/" + kLammpsPairSeries);
    out.precision(17);
    out << "# tangle pair test series\n# step u_m force_N\n";
    for (std::size_t k = 0; k < ours.rows.size(); ++k)
      out << 541 * k << " " << ours.number(k, "u_m") << " " << 1.02 * ours.number(k, "force_N") << "\n";
  }
  const LammpsSeries series = read_lammps_series(lmp + "/" + kLammpsPairSeries);
  ASSERT_EQ(series.columns, (std::vector<std::string>{"u_m", "force_N"}));
  EXPECT_EQ(series.rows.size(), ours.rows.size());
  ASSERT_EQ(run_compare_lammps({run, lmp, ""}), 0);
  const CsvRows compared = read_csv(lmp + "/compare_lammps.csv");
  ASSERT_GT(compared.rows.size(), 10u);
  double ours_max = 0, theirs_max = 0;
  for (std::size_t k = 0; k < compared.rows.size(); ++k) {
    ours_max = std::max(ours_max, compared.number(k, "force_N_tangle"));
    theirs_max = std::max(theirs_max, compared.number(k, "force_N_lammps"));
  }
  EXPECT_NEAR(theirs_max / ours_max, 1.02, 1e-9);
  std::ofstream(lmp + "/broken.txt") << "1 2 3\n";
  EXPECT_THROW(read_lammps_series(lmp + "/broken.txt"), InputError);
}

// The exported pair test run by LAMMPS gives tangle's explicit strength within 2 % (theta 90,
// mu 0 and 0.3, Hertz and Hooke), at the same rate and masses. Registered (label long) only when
// CMake found a LAMMPS, whose path it passes as TANGLE_LAMMPS.
TEST(LammpsRun, ExportedPairTestGivesTangleStrength) {
  const char* found = std::getenv("TANGLE_LAMMPS");
  ASSERT_TRUE(found && *found) << "TANGLE_LAMMPS names no LAMMPS binary";
  const std::string lmp = found;
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"contact.friction=0"}, {"contact.friction=0.3"},
        {"contact.friction=0.3", "contact.law=hooke", "contact.normal_stiffness=1e6"}}) {
    std::vector<std::string> all = {"output.vtk=false", "output.plots=false", "pair_test.max_extension=0.15"};
    all.insert(all.end(), sets.begin(), sets.end());
    std::string name;
    for (const std::string& s : sets) name += s + " ";
    SCOPED_TRACE(name);
    const std::string run = (fs::temp_directory_path() / "tangle_lammps_pair_run").string();
    const std::string dir = (fs::temp_directory_path() / "tangle_lammps_pair_deck").string();
    fs::remove_all(run);
    fs::remove_all(dir);
    const SceneSpec scene = pair_scene(all);
    ASSERT_EQ(run_job(scene, run), 0);
    export_lammps(scene, dir);
    const ProcessEnd end = wait_process(start_process({"/bin/sh", "-c", "cd " + dir + " && " + lmp + " -in in.tangle"},
                                                      dir + "/console.txt"),
                                        3000);
    ASSERT_EQ(end.exit_code, 0) << "see " << dir << "/console.txt";
    const LammpsSeries theirs = read_lammps_series(dir + "/" + kLammpsPairSeries);
    const CsvRows ours = read_csv(run + "/pair_summary.csv");
    double theirs_max = 0;
    for (const auto& row : theirs.rows) theirs_max = std::max(theirs_max, row[theirs.column("force_N")]);
    EXPECT_NEAR(theirs_max / ours.number(0, "strength_N"), 1, 0.02);
  }
}

}  // namespace
}  // namespace tangle
