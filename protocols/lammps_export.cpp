#include "protocols/lammps_export.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>

#include "models/model_spec.hpp"
#include "protocols/protocol.hpp"
#include "protocols/run.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

std::string num(double v) { return format_number(v); }

/// A LAMMPS ID from a tangle name: letters, digits and underscores.
std::string lammps_id(const std::string& name) {
  std::string id = name;
  for (char& ch : id)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_') ch = '_';
  return id;
}

/// "1:10 15 20:25": the atom IDs (1-based) of sphere indices, as LAMMPS `group id` ranges.
std::string id_ranges(std::vector<int> spheres) {
  std::sort(spheres.begin(), spheres.end());
  std::string text;
  for (std::size_t k = 0; k < spheres.size();) {
    std::size_t end = k;
    while (end + 1 < spheres.size() && spheres[end + 1] == spheres[end] + 1) ++end;
    text += (text.empty() ? "" : " ") + std::to_string(spheres[k] + 1) +
            (end > k ? ":" + std::to_string(spheres[end] + 1) : std::string());
    k = end + 1;
  }
  return text;
}

/// The refusals: scene features LAMMPS BPM + GRANULAR cannot express, each named by its key.
void refuse_what_lammps_cannot_express(const SceneSpec& scene, const ModelSpec& spec, const System& system) {
  SceneProblems problems;
  for (const auto& [name, shape] : scene.shapes)
    if (shape.yield_stress > 0)
      problems.add(scene, "shapes." + name + ".yield_stress",
                   "LAMMPS bpm/rotational bonds are elastic: the plastic hinge has no counterpart", "Pa",
                   number_text(shape.yield_stress));
  if (scene.table("solver")->number("local_damping") > 0)
    problems.add(scene, "solver.local_damping", "LAMMPS has no Cundall local damping (fix viscous is another law)");
  for (std::size_t k = 0; k < spec.rods.size(); ++k)
    if (std::isfinite(spec.rods[k].bottom))
      problems.add(scene, "rods[" + std::to_string(k) + "].bottom",
                   "a rod ending in a hemisphere: a LAMMPS region wall has no such shape (leave the key out for a rod "
                   "without end)",
                   "m");
  if (spec.self_contact) {
    // LAMMPS BPM needs special_bonds lj 0 1 1: only bonded pairs are kept out of contact.
    int overlapping = 0;
    std::string example;
    for (const std::uint64_t key : system.exclusions.keys()) {
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
      if (b - a == 1) continue;  // a bond: consecutive spheres of a chain
      const double gap = (system.spheres.x[a] - system.spheres.x[b]).norm() -
                         (system.spheres.radius[a] + system.spheres.radius[b]);
      if (gap < -1e-9 * system.spheres.radius[a]) {
        if (++overlapping == 1)
          example = format(" (e.g. spheres %d and %d of particle '%s')", a, b,
                           system.particles[system.spheres.particle[a]].name.c_str());
      }
    }
    if (overlapping > 0)
      problems.add(scene, "contact.self_contact",
                   std::to_string(overlapping) + " pairs of spheres of one particle overlap as built without a bond" +
                       example +
                       ": tangle keeps them out of contact, LAMMPS BPM (special_bonds lj 0 1 1) cannot; export with "
                       "--set contact.self_contact=false (LAMMPS then excludes every pair within a particle)");
  }
  problems.throw_if_any();
}

/// Atom types: one per sphere radius (the contact coefficients depend on the radii).
struct AtomTypes {
  std::vector<double> radius;  ///< of each type
  std::vector<int> of_sphere;  ///< 1-based type of each sphere

  explicit AtomTypes(const Spheres& s) {
    for (double r : s.radius) {
      auto it = std::find(radius.begin(), radius.end(), r);
      if (it == radius.end()) radius.push_back(r), it = radius.end() - 1;
      of_sphere.push_back(static_cast<int>(it - radius.begin()) + 1);
    }
  }
};

/// Bond types: one per set of stiffnesses (k_r, k_s, k_t, k_b) [N/m, N/m, N m/rad, N m/rad],
/// sets within round-off of each other (bonds of one spacing, rotated) being one.
struct BondTypes {
  std::vector<std::array<double, 4>> coefficients;
  std::vector<int> of_bond;  ///< 1-based
  bool anisotropic = false;  ///< some bond has k_b2 != k_b1

  explicit BondTypes(const std::vector<Bond>& bonds) {
    for (const Bond& b : bonds) {
      const std::array<double, 4> c = {b.k_r, b.k_s, b.k_t, b.k_b1};
      anisotropic = anisotropic || !same(b.k_b2, b.k_b1);
      auto it = std::find_if(coefficients.begin(), coefficients.end(), [&](const std::array<double, 4>& t) {
        return same(t[0], c[0]) && same(t[1], c[1]) && same(t[2], c[2]) && same(t[3], c[3]);
      });
      if (it == coefficients.end()) coefficients.push_back(c), it = coefficients.end() - 1;
      of_bond.push_back(static_cast<int>(it - coefficients.begin()) + 1);
    }
  }
  static bool same(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }
};

/// LAMMPS granular normal coefficient for spheres (or a boundary) of effective radius R_eff:
/// hertz F = k_n sqrt(R_eff) delta^1.5 against tangle's K_n delta^1.5 / sqrt(4 R_eff), so
/// k_n = K_n / (2 R_eff); hooke F = k_n delta, k_n = K_n.
double lammps_normal_coefficient(const ModelSpec& spec, double r_eff) {
  return spec.law == "hertz" ? spec.normal_stiffness / (2 * r_eff) : spec.normal_stiffness;
}

/// The granular model arguments after the normal coefficient: restitution damping, linear
/// history friction without tangential damping.
std::string granular_rest(const ModelSpec& spec) {
  return num(spec.restitution) + " damping coeff_restitution tangential linear_history " +
         num(spec.tangential_ratio * spec.normal_stiffness) + " 0.0 " + num(spec.friction);
}

std::string data_file(const SceneSpec& scene, const System& sys, const AtomTypes& atoms, const BondTypes& bonds) {
  const Spheres& s = sys.spheres;
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  double r_max = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    lo = lo.cwiseMin(s.x[i]);
    hi = hi.cwiseMax(s.x[i]);
    r_max = std::max(r_max, s.radius[i]);
  }
  const double margin = 4 * r_max;
  std::ostringstream out;
  out << "LAMMPS data file: scene '" << scene.name << "' exported by tangle " TANGLE_VERSION "\n\n"
      << s.size() << " atoms\n" << sys.bonds.size() << " bonds\n" << atoms.radius.size() << " atom types\n"
      << bonds.coefficients.size() << " bond types\n\n";
  const char* axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    out << num(lo[a] - margin) << " " << num(hi[a] + margin) << " " << axis[a] << "lo " << axis[a] << "hi\n";
  out << "\nAtoms # bpm/sphere\n\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double volume = 4.0 / 3.0 * M_PI * std::pow(s.radius[i], 3);
    out << i + 1 << " " << s.particle[i] + 1 << " " << atoms.of_sphere[i] << " " << num(2 * s.radius[i]) << " "
        << num(s.mass[i] / volume) << " " << num(s.x[i].x()) << " " << num(s.x[i].y()) << " " << num(s.x[i].z())
        << "\n";
  }
  out << "\nBonds\n\n";
  for (std::size_t k = 0; k < sys.bonds.size(); ++k)
    out << k + 1 << " " << bonds.of_bond[k] << " " << sys.bonds[k].i + 1 << " " << sys.bonds[k].j + 1 << "\n";
  return out.str();
}

/// The prescribed motion of one group: its velocity reached over its ramp, as `fix move
/// variable` displacement and velocity formulas of the simulated time.
std::string group_motion(const GroupSpec& g, const std::string& id) {
  const double T = g.ramp_time;
  const std::string disp = T > 0 ? format("(time<%s)*%s*((time/%s)^3-0.5*(time/%s)^4)+(time>=%s)*(time-0.5*%s)",
                                          num(T).c_str(), num(T).c_str(), num(T).c_str(), num(T).c_str(),
                                          num(T).c_str(), num(T).c_str())
                                 : std::string("time");
  const std::string speed =
      T > 0 ? format("(time<%s)*(3*(time/%s)^2-2*(time/%s)^3)+(time>=%s)", num(T).c_str(), num(T).c_str(),
                     num(T).c_str(), num(T).c_str())
            : std::string("1");
  std::ostringstream out;
  const char* axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const double v = g.motion == GroupSpec::Motion::Velocity ? g.velocity[a] : 0.0;
    out << "variable d" << axis[a] << "_" << id << " equal \"" << (v == 0 ? "0" : num(v) + "*(" + disp + ")") << "\"\n"
        << "variable v" << axis[a] << "_" << id << " equal \"" << (v == 0 ? "0" : num(v) + "*(" + speed + ")")
        << "\"\n";
  }
  out << "fix move_" << id << " " << id << " move variable v_dx_" << id << " v_dy_" << id << " v_dz_" << id
      << " v_vx_" << id << " v_vy_" << id << " v_vz_" << id << "\n";
  return out.str();
}

/// One wall: an axis-aligned plane as `fix wall/gran`, any other as a plane region.
std::string wall_fix(const WallSpec& w, const ModelSpec& spec, const std::string& group, double radius) {
  const Vec3 n = w.normal.normalized();
  const std::string id = lammps_id(w.name);
  // A plane is a sphere of infinite radius: R_eff = r.
  const std::string model = "granular " + spec.law + " " + num(lammps_normal_coefficient(spec, radius)) + " " +
                            granular_rest(spec);
  for (int a = 0; a < 3; ++a)
    if (std::abs(std::abs(n[a]) - 1) < 1e-15) {
      const std::string plane = std::string(1, "xyz"[a]) + "plane " +
                                (n[a] > 0 ? num(w.point[a]) + " NULL" : "NULL " + num(w.point[a]));
      return "fix wall_" + id + " " + group + " wall/gran " + model + " " + plane + "\n";
    }
  return "region wall_" + id + " plane " + num(w.point.x()) + " " + num(w.point.y()) + " " + num(w.point.z()) + " " +
         num(n.x()) + " " + num(n.y()) + " " + num(n.z()) + " side in units box\n" + "fix wall_" + id + " " + group +
         " wall/gran/region " + model + " region wall_" + id + "\n";
}

/// One rod without end: an infinite vertical cylinder region the spheres stay outside of.
std::string rod_fix(const RodSpec& r, const ModelSpec& spec, const std::string& group, double radius) {
  const std::string id = lammps_id(r.name);
  const double r_eff = radius * r.radius / (radius + r.radius);
  return "region rod_" + id + " cylinder z " + num(r.x) + " " + num(r.y) + " " + num(r.radius) +
         " INF INF side out units box\n" + "fix rod_" + id + " " + group + " wall/gran/region granular " + spec.law +
         " " + num(lammps_normal_coefficient(spec, r_eff)) + " " + granular_rest(spec) + " region rod_" + id + "\n";
}

/// The series of the run: kinetic energy and each group's reaction R_g = -(sum of the forces
/// on its spheres), and for the pair test the clamp separation u and F = (R_C.x - R_A.x) / 2.
std::string outputs(const SceneSpec& scene, const std::vector<std::string>& group_ids, long every) {
  std::ostringstream out;
  out << "compute ke_translation all ke\ncompute ke_rotation all erotate/sphere\n"
      << "variable kinetic_energy_J equal c_ke_translation+c_ke_rotation\n";
  std::string columns = "v_kinetic_energy_J", names = "time_s kinetic_energy_J";
  out << "variable time_s equal time\n";
  for (std::size_t k = 0; k < scene.groups.size(); ++k) {
    const std::string& id = group_ids[k];
    out << "compute force_" << id << " " << id << " reduce sum fx fy fz\n";
    for (int a = 0; a < 3; ++a) {
      const std::string name = scene.groups[k].name + "_reaction_" + "xyz"[a] + "_N";
      out << "variable " << lammps_id(name) << " equal -c_force_" << id << "[" << a + 1 << "]\n";
      columns += " v_" + lammps_id(name);
      names += " " + name;
    }
  }
  out << "fix dynamics_series all ave/time " << every << " 1 " << every << " v_time_s " << columns << " file "
      << kLammpsDynamicsSeries << " title1 \"# tangle dynamics series\" title2 \"# step " << names << "\"\n";
  if (scene.table("pair_test")) {
    out << "variable u_m equal \"(v_dx_clamp_C-v_dx_clamp_A)\"\n"
        << "variable force_N equal \"0.5*(v_clamp_C_reaction_x_N-v_clamp_A_reaction_x_N)\"\n"
        << "fix pair_series all ave/time " << every << " 1 " << every << " v_u_m v_force_N file " << kLammpsPairSeries
        << " title1 \"# tangle pair test series\" title2 \"# step u_m force_N\"\n";
  }
  return out.str();
}

/// The steps of the run and between rows of its series: the pair test's sample interval, or
/// at most 2000 rows.
void run_length(const SceneSpec& scene, LammpsDeck& deck) {
  deck.steps = std::max(1L, std::lround(protocol_of(scene).extent(scene).time / deck.time_step));
  deck.sample_every = std::max(1L, deck.steps / 2000);
  if (const ValueTable* pair = scene.table("pair_test")) {
    const ShapeSpec& shape = scene.shapes.at(pair->text("shape"));
    const double l = find_shape_kind(shape.kind)->reference_length(shape.values);
    deck.sample_every = std::max(
        1L, std::lround(pair->number("sample_extension") * l / (2 * pair->number("pull_speed")) / deck.time_step));
  }
}

/// The approximations and choices the deck's header states.
std::vector<std::string> deck_notes(const SceneSpec& scene, const ModelSpec& spec, const BondTypes& bonds) {
  std::vector<std::string> notes;
  if (bonds.anisotropic)
    notes.push_back("bpm/rotational has one bending stiffness: k_b is tangle's k_b1 = E I1 / s (bending in the "
                    "backbone's plane); bending out of the plane (k_b2 = E I2 / s) is as stiff in LAMMPS");
  if (scene.table("solver")->text("kind") == "quasistatic")
    notes.push_back("the scene asks for the quasi-static path: the deck runs the explicit path's dynamics");
  if (!spec.self_contact)
    notes.push_back("no contact within a particle (contact.self_contact = false): neigh_modify exclude "
                    "molecule/intra");
  return notes;
}

/// The header, the system's settings, the bonds and the contacts between spheres.
std::string model_commands(const SceneSpec& scene, const ModelSpec& spec, const LammpsDeck& deck,
                           const AtomTypes& atoms, const BondTypes& bonds, double skin) {
  double r_max = 0;
  for (double r : atoms.radius) r_max = std::max(r_max, r);
  std::ostringstream in;
  in << "# LAMMPS input (BPM and GRANULAR packages): scene '" << scene.name << "' from " << scene.source
     << ", exported by tangle " TANGLE_VERSION " (docs/design.md section 10).\n"
     << "# Run in this folder: lmp -in in.tangle (or mpirun -np N lmp -in in.tangle).\n"
     << "# Same spheres, masses (solver.mass_scale included), bonds, contacts, boundaries, motions and time step\n"
     << "# as tangle's explicit path; series in tangle's column names: " << kLammpsDynamicsSeries
     << (scene.table("pair_test") ? std::string(", ") + kLammpsPairSeries : std::string()) << ".\n";
  for (const std::string& note : deck.notes) in << "# Note: " << note << ".\n";
  in << "\nunits si\ndimension 3\nboundary m m m\natom_style bpm/sphere\n"
     << "special_bonds lj 0 1 1 coul 1 1 1\nnewton on off\n"
     << "comm_modify vel yes cutoff " << num(4 * (r_max + skin)) << "\n"
     << "read_data tangle.data\n\n"
     << "# Bonds: k_r = E A / s, k_s = G A / s, k_t = G J / s, k_b = E I1 / s; never broken, undamped.\n"
     << "bond_style bpm/rotational break no smooth no\n";
  for (std::size_t t = 0; t < bonds.coefficients.size(); ++t) {
    const auto& c = bonds.coefficients[t];
    in << "bond_coeff " << t + 1 << " " << num(c[0]) << " " << num(c[1]) << " " << num(c[2]) << " " << num(c[3])
       << " 1.0 1.0 1.0 1.0 0.0 0.0 0.0 0.0\n";
  }
  in << "\n# Contacts: " << spec.law << (spec.law == "hertz" ? " k_n = K_n / (2 R_eff)" : " k_n = K_n")
     << ", restitution damping, linear history friction k_t = tangential_ratio K_n without tangential damping.\n"
     << "pair_style granular\n";
  for (std::size_t a = 0; a < atoms.radius.size(); ++a)
    for (std::size_t b = a; b < atoms.radius.size(); ++b) {
      const double ra = atoms.radius[a], rb = atoms.radius[b];
      in << "pair_coeff " << a + 1 << " " << b + 1 << " " << spec.law << " "
         << num(lammps_normal_coefficient(spec, ra * rb / (ra + rb))) << " " << granular_rest(spec) << "\n";
    }
  in << "neighbor " << num(skin) << " bin\nneigh_modify every 1 delay 0 check yes"
     << (spec.self_contact ? "" : " exclude molecule/intra all") << "\n"
     << "timestep " << num(deck.time_step) << "\n\n";
  return in.str();
}

/// The groups and their motions, the integrator of the others, gravity, walls and rods; the
/// groups' LAMMPS IDs are returned in `ids`.
std::string motion_commands(const SceneSpec& scene, const ModelSpec& spec, const BuiltScene& built,
                            const AtomTypes& atoms, std::vector<std::string>& ids) {
  std::ostringstream in;
  std::string moved;
  for (const GroupSpec& g : scene.groups) {
    ids.push_back(lammps_id(g.name));
    in << "group " << ids.back() << " id " << id_ranges(built.groups.at(g.name)) << "\n";
    moved += " " + ids.back();
  }
  if (moved.empty()) in << "fix integrate all nve/bpm/sphere\n";
  else in << "group mobile subtract all" << moved << "\nfix integrate mobile nve/bpm/sphere\n";
  for (std::size_t k = 0; k < scene.groups.size(); ++k) in << group_motion(scene.groups[k], ids[k]);
  if (spec.gravity && spec.gravity->norm() > 0) {
    const Vec3 g = *spec.gravity;
    in << "fix gravity all gravity " << num(g.norm()) << " vector " << num(g.x() / g.norm()) << " "
       << num(g.y() / g.norm()) << " " << num(g.z() / g.norm()) << "\n";
  }
  for (std::size_t t = 0; t < atoms.radius.size(); ++t) {
    if (spec.walls.empty() && spec.rods.empty()) break;
    const std::string group = atoms.radius.size() == 1 ? std::string("all") : "type_" + std::to_string(t + 1);
    if (group != "all") in << "group " << group << " type " << t + 1 << "\n";
    for (const WallSpec& w : spec.walls) in << wall_fix(w, spec, group, atoms.radius[t]);
    for (const RodSpec& r : spec.rods) in << rod_fix(r, spec, group, atoms.radius[t]);
  }
  return in.str();
}

}  // namespace

LammpsDeck lammps_deck(const SceneSpec& scene) {
  if (scene.table("bundle_test"))
    throw scene.error("bundle_test",
                      "the staged bundle protocol (pour, claws, walls off, pull) has no LAMMPS export: it switches "
                      "stages on criteria a LAMMPS input script does not evaluate");
  BuiltScene built = build_run_system(scene);
  const ModelSpec spec = model_spec(scene);
  refuse_what_lammps_cannot_express(scene, spec, built.system);
  const AtomTypes atoms(built.system.spheres);
  const BondTypes bonds(built.system.bonds);
  LammpsDeck deck;
  deck.data = data_file(scene, built.system, atoms, bonds);  // the system as built, before a solver touches it
  const std::unique_ptr<Model> model = assemble_run_model(scene, built.system);
  deck.time_step = explicit_time_step(scene, built, *model);
  run_length(scene, deck);
  deck.notes = deck_notes(scene, spec, bonds);
  std::vector<std::string> group_ids;
  deck.input = model_commands(scene, spec, deck, atoms, bonds, model->skin());
  deck.input += motion_commands(scene, spec, built, atoms, group_ids);  // fills group_ids
  deck.input += "\n" + outputs(scene, group_ids, deck.sample_every) + "thermo " +
                std::to_string(deck.sample_every * 10) + "\nthermo_style custom step time ke v_kinetic_energy_J\nrun " +
                std::to_string(deck.steps) + "\n";
  return deck;
}

LammpsDeck export_lammps(const SceneSpec& scene, const std::string& dir) {
  const LammpsDeck deck = lammps_deck(scene);
  ensure_directory(dir);
  write_file_atomically(dir + "/tangle.data", deck.data);
  write_file_atomically(dir + "/in.tangle", deck.input);
  write_file_atomically(dir + "/scene.resolved.toml", scene.resolved_toml);
  return deck;
}

int LammpsSeries::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

LammpsSeries read_lammps_series(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the LAMMPS series");
  LammpsSeries series;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# step ", 0) == 0) {
      std::istringstream names(line.substr(7));
      for (std::string name; names >> name;) series.columns.push_back(name);
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    if (series.columns.empty()) throw InputError(path + ": a row before the \"# step ...\" header");
    std::istringstream cells(line);
    double step = 0;
    std::vector<double> row(series.columns.size());
    cells >> step;
    for (double& v : row) cells >> v;
    if (!cells) throw InputError(path + ": a row with fewer values than the header's " +
                                 std::to_string(series.columns.size()) + " columns: " + shortened(line, 80));
    series.rows.push_back(std::move(row));
  }
  if (series.columns.empty()) throw InputError(path + ": no \"# step ...\" header: not a series tangle's deck writes");
  return series;
}

}  // namespace tangle
