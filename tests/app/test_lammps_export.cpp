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
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/lammps.hpp"
#include "bundle_scenes.hpp"
#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "protocols/lammps_export.hpp"
#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "src/io/state_file.hpp"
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
// k_n = K_n / (2 r) (a plane as a sphere of infinite radius); a rod is a cylinder region, on
// whose side LAMMPS' Hertz force k_n sqrt(R_L) delta^1.5 (R_L = 2 r R / (r + 2 R): LAMMPS takes
// a cylinder's curvature radius as 2R) equals tangle's K_n delta^1.5 / sqrt(4 r R / (r + R));
// gravity as the scene gives it.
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
  const double R = rod.number("radius"), r = 0.5 * kD, delta = 1e-5;
  const double lammps = std::stod(words(rods[0])[6]) * std::sqrt(2 * r * R / (r + 2 * R)) * std::pow(delta, 1.5);
  EXPECT_NEAR(lammps / (K_n * std::pow(delta, 1.5) / std::sqrt(4 * r * R / (r + R))), 1, 1e-12) << rods[0];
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
  refused(load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/bundle.toml"), "bundle_test");  // no pile
  // Without self-contact the closed staple is exported, every same-particle pair excluded.
  const LammpsDeck deck = lammps_deck(pair_scene({"shapes.staple.theta=20", "contact.self_contact=false"}));
  EXPECT_NE(deck.input.find("neigh_modify every 1 delay 0 check yes exclude molecule/intra all"), std::string::npos);
}

// A closed staple (theta 20) has elbow spheres that overlap as built, which tangle keeps out of
// contact. BPM keeps only bonded pairs out, so the deck joins exactly the overlapping pairs of
// one particle (found here from the data file's geometry) by bonds of zero stiffness.
TEST(LammpsExport, OverlappingSpheresOfOneStapleAreJoinedByBondsOfZeroStiffness) {
  const LammpsDeck deck = lammps_deck(pair_scene({"shapes.staple.theta=20"}));
  const DataFile data(deck.data);
  int zero_type = 0;
  for (const std::string& line : lines_starting(deck.input, "bond_coeff ")) {
    const std::vector<std::string> w = words(line);
    if (std::stod(w[2]) == 0 && std::stod(w[3]) == 0 && std::stod(w[4]) == 0 && std::stod(w[5]) == 0)
      zero_type = std::stoi(w[1]);
  }
  ASSERT_GT(zero_type, 0) << deck.input;
  std::set<std::pair<int, int>> joined;
  for (const DataFile::BondRow& b : data.bonds)
    if (b.type == zero_type) joined.insert(std::minmax(b.i, b.j));
  std::set<std::pair<int, int>> overlapping;
  for (std::size_t i = 0; i < data.atoms.size(); ++i)
    for (std::size_t j = i + 2; j < data.atoms.size(); ++j)
      if (data.atoms[i].molecule == data.atoms[j].molecule &&
          (data.atoms[i].x - data.atoms[j].x).norm() < 0.5 * (data.atoms[i].diameter + data.atoms[j].diameter) - 1e-12)
        overlapping.insert({int(i), int(j)});
  EXPECT_FALSE(overlapping.empty());
  EXPECT_EQ(joined, overlapping);
  EXPECT_EQ(deck.input.find("exclude molecule/intra"), std::string::npos);
}

/// The words of the `set atom` lines of a bundle deck's pile, by atom (0-based).
std::map<int, std::map<std::string, std::vector<double>>> pile_settings(const std::string& pile) {
  std::map<int, std::map<std::string, std::vector<double>>> atoms;
  for (const std::string& line : lines_starting(pile, "set atom ")) {
    const std::vector<std::string> w = words(line);
    auto& atom = atoms[std::stoi(w[2]) - 1];
    std::string key;
    for (std::size_t k = 3; k < w.size(); ++k)
      if (std::isalpha(static_cast<unsigned char>(w[k][0]))) key = w[k];
      else atom[key].push_back(std::stod(w[k]));
  }
  return atoms;
}

/// The rotation LAMMPS' `set quat a b c theta` (theta in degrees) gives.
Quat lammps_rotation(const std::vector<double>& v) {
  return Quat(Eigen::AngleAxisd(v.at(3) * M_PI / 180, Vec3(v.at(0), v.at(1), v.at(2)).normalized()));
}

// The deck of a bundle pulls the clawed pile it is given: the data file holds the staples as
// built (the bonds' stress-free reference), then every sphere is set where the pile has it,
// rotated so that each bond's built vector, turned by its sphere's rotation, is the pile's bond
// vector (a settled pile is barely bent); the side walls are gone, the floor stays; each claw's
// three rods are round-ended cylinders at x = -+L0/2 that move apart at pull_speed / 2; the run
// lasts the pull, and its series names the claws' forces as bundle_force.csv does.
TEST(LammpsExport, BundleDeckPullsTheClawedPileWhereTheStateHasIt) {
  const std::vector<std::string> sets = {"contact.self_contact=false", "bundle_test.max_strain=0.01"};
  const SceneSpec scene = load_scene_text(kSmallPile, "<small pile>", sets);
  const std::string run = (fs::temp_directory_path() / "tangle_lammps_bundle_run").string();
  fs::remove_all(run);
  ASSERT_EQ(run_job(scene, run), 0);
  const LammpsDeck deck = lammps_deck(scene, run + "/clawed.state");
  const DataFile data(deck.data);
  const auto pile = pile_settings(deck.pile);
  ASSERT_EQ(pile.size(), data.atoms.size());
  double largest_mismatch = 0, largest_motion = 0, lowest = HUGE_VAL;
  for (const DataFile::BondRow& b : data.bonds) {
    const Vec3 built = data.atoms[b.j].x - data.atoms[b.i].x;
    const Vec3 now = Vec3(pile.at(b.j).at("x")[0], pile.at(b.j).at("y")[0], pile.at(b.j).at("z")[0]) -
                     Vec3(pile.at(b.i).at("x")[0], pile.at(b.i).at("y")[0], pile.at(b.i).at("z")[0]);
    largest_mismatch = std::max(largest_mismatch, (lammps_rotation(pile.at(b.i).at("quat")) * built - now).norm() / built.norm());
  }
  for (const auto& [i, atom] : pile) {
    const Vec3 x(atom.at("x")[0], atom.at("y")[0], atom.at("z")[0]);
    largest_motion = std::max(largest_motion, (x - data.atoms[i].x).norm());
    lowest = std::min(lowest, x.z());
    ASSERT_EQ(atom.at("omega").size(), 3u);
    ASSERT_EQ(atom.at("vx").size(), 1u);
  }
  EXPECT_LT(largest_mismatch, 0.01) << "the built bond vectors turned by the spheres' rotations";
  EXPECT_GT(largest_motion, 10 * kD) << "the pile settled below where it was inserted";
  EXPECT_GT(lowest, 0.25 * kD) << "every sphere above the floor";

  const double L0 = 20e-3, v = 0.3, R = 0.6e-3;  // kSmallPile's claw separation, pull speed; the rods' radius
  // Each rod's radius as the clawed pile has it (a grown rod held back by a staple is thinner).
  BuiltScene built = build_scene(scene);
  Model model(built.system, model_spec(scene));
  StateReader state(run + "/clawed.state");
  read_spheres(state, built.system);
  model.read_state(state);
  std::map<std::string, double> radius;
  for (const auto& boundary : model.boundary_contacts()->boundaries())
    if (const auto* rod = dynamic_cast<const Rod*>(boundary.get())) radius[rod->name()] = rod->radius();
  EXPECT_EQ(lines_starting(deck.input, "run 0").size(), 1u);
  EXPECT_EQ(lines_starting(deck.input, "include tangle.pile").size(), 1u);
  EXPECT_EQ(lines_starting(deck.input, "fix wall_floor all wall/gran").size(), 1u);
  EXPECT_TRUE(lines_starting(deck.input, "fix wall_side").empty()) << "the side walls are removed for the pull";
  for (const char claw : {'A', 'B'}) {
    const double sign = claw == 'A' ? -1 : 1;
    for (int k = 1; k <= 3; ++k) {
      const std::string id = std::string("rod_claw_") + claw + "_" + std::to_string(k);
      const std::vector<std::string> region = words(lines_starting(deck.input, "region " + id + " ").at(0));
      ASSERT_EQ(region[2], "cylinder");
      EXPECT_NEAR(std::stod(region[4]), sign * L0 / 2, 1e-12);
      const double r = radius.at(std::string("claw_") + claw + "_" + std::to_string(k));
      EXPECT_GT(r, 0.5 * R);
      EXPECT_NEAR(std::stod(region[6]), r, 1e-15);
      // The rounded end's centre z_b at or above the claws' clearance, inside the box; the flat
      // end 2r/3 below z_b.
      const double flat = std::stod(region[7]), bottom = flat + 2 * r / 3;
      EXPECT_GE(bottom, 1e-3 - 1e-12);
      EXPECT_LT(bottom, 8e-3);
      const std::string dx = lines_starting(deck.input, "variable dx_" + id + " ").at(0);
      EXPECT_NE(dx.find(std::string("\"") + (claw == 'A' ? "-" : "") + "0.15*("), std::string::npos) << dx;
      EXPECT_NE(lines_starting(deck.input, "fix " + id + " all wall/gran/region").at(0).find(" contacts"),
                std::string::npos);
    }
  }
  const std::string series = lines_starting(deck.input, "fix bundle_series ").at(0);
  EXPECT_NE(series.find("# step strain separation_m force_N claw_A_N claw_B_N kinetic_energy_J time_s"),
            std::string::npos);
  const double ramp_strain = 0.01;  // the default
  EXPECT_NEAR(deck.steps * deck.time_step, (0.01 + ramp_strain) * L0 / v, 2 * deck.time_step);

  auto refused = [&](const std::string& state, const std::vector<std::string>& more, const std::string& named) {
    std::vector<std::string> all = sets;
    all.insert(all.end(), more.begin(), more.end());
    try {
      lammps_deck(load_scene_text(kSmallPile, "<small pile>", all), state);
      ADD_FAILURE() << "exported: " << named;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  };
  refused(run + "/poured.state", {}, "not one written after the pour stage");
  refused(run + "/clawed.state", {"bundle_test.pull_damping=0.1"}, "bundle_test.pull_damping");
  refused("", {}, "--from DIR/clawed.state");
  EXPECT_THROW(lammps_deck(pair_scene(), run + "/clawed.state"), InputError);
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
// mu 0 and 0.3, Hertz and Hooke; theta 60, whose overlapping elbow spheres the deck keeps out of
// contact by bonds of zero stiffness), at the same rate and masses. Registered (label long) only when
// CMake found a LAMMPS, whose path it passes as TANGLE_LAMMPS.
TEST(LammpsRun, ExportedPairTestGivesTangleStrength) {
  const char* found = std::getenv("TANGLE_LAMMPS");
  ASSERT_TRUE(found && *found) << "TANGLE_LAMMPS names no LAMMPS binary";
  const std::string lmp = found;
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"contact.friction=0"}, {"contact.friction=0.3"},
        {"contact.friction=0.3", "contact.law=hooke", "contact.normal_stiffness=1e6"},
        {"contact.friction=0.3", "shapes.staple.theta=60"}}) {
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

// The exported bundle pull run by LAMMPS from the same clawed pile (12 staples, rods with
// rounded ends moving apart) follows tangle's explicit F(strain): the mean force over the common
// range of strain, the work of the pull per unit strain, within 5 %. Not the height of the
// peak: that is one spike of a jagged curve, where a staple slips off a hook, and the deck's
// model differs from tangle's there (bpm/rotational has one bending stiffness, docs/design.md §10).
TEST(LammpsRun, ExportedBundlePullFollowsTangleForceCurve) {
  const char* found = std::getenv("TANGLE_LAMMPS");
  ASSERT_TRUE(found && *found) << "TANGLE_LAMMPS names no LAMMPS binary";
  const SceneSpec scene = load_scene_text(kSmallPile, "<small pile>", {"contact.self_contact=false"});
  const std::string run = (fs::temp_directory_path() / "tangle_lammps_bundle_pull").string();
  const std::string dir = (fs::temp_directory_path() / "tangle_lammps_bundle_deck").string();
  fs::remove_all(run);
  fs::remove_all(dir);
  ASSERT_EQ(run_job(scene, run), 0);
  export_lammps(scene, dir, run + "/clawed.state");
  const ProcessEnd end = wait_process(
      start_process({"/bin/sh", "-c", "cd " + dir + " && " + std::string(found) + " -in in.tangle"}, dir + "/console.txt"),
      3000);
  ASSERT_EQ(end.exit_code, 0) << "see " << dir << "/console.txt";
  ASSERT_EQ(run_compare_lammps({run, dir, ""}), 0);
  const CsvRows compared = read_csv(dir + "/compare_lammps.csv");
  ASSERT_GT(compared.rows.size(), 20u);
  double ours = 0, theirs = 0;
  for (std::size_t k = 0; k < compared.rows.size(); ++k) {
    ours += compared.number(k, "force_N_tangle");
    theirs += compared.number(k, "force_N_lammps");
  }
  EXPECT_NEAR(theirs / ours, 1, 0.05);
}

}  // namespace
}  // namespace tangle
