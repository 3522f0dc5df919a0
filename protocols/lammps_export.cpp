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

#include "models/boundary.hpp"
#include "models/model_spec.hpp"
#include "protocols/bundle_pile.hpp"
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
void refuse_what_lammps_cannot_express(const SceneSpec& scene) {
  SceneProblems problems;
  for (const auto& [name, shape] : scene.shapes)
    if (shape.yield_stress > 0)
      problems.add(scene, "shapes." + name + ".yield_stress",
                   "LAMMPS bpm/rotational bonds are elastic: the plastic hinge has no counterpart", "Pa",
                   number_text(shape.yield_stress));
  const char* no_local_damping = "LAMMPS has no Cundall local damping (fix viscous is another law)";
  if (scene.table("solver")->number("local_damping") > 0) problems.add(scene, "solver.local_damping", no_local_damping);
  if (const ValueTable* bundle = scene.table("bundle_test"); bundle && bundle->number("pull_damping") > 0)
    problems.add(scene, "bundle_test.pull_damping", no_local_damping);
  problems.throw_if_any();
}

/// The pairs of spheres tangle keeps out of contact without a bond between them: with
/// self-contact, those of one particle that overlap as built (docs/design.md §10). LAMMPS BPM
/// keeps only bonded pairs out of contact (special_bonds lj 0 1 1), so the deck joins these by
/// bonds of zero stiffness. Without self-contact the deck excludes every pair of a particle.
std::vector<std::pair<int, int>> unbonded_exclusions(const System& system, const ModelSpec& spec) {
  if (!spec.self_contact) return {};
  std::set<std::pair<int, int>> bonded;
  for (const Bond& b : system.bonds) bonded.insert(std::minmax(b.i, b.j));
  std::vector<std::pair<int, int>> pairs;
  for (const std::uint64_t key : system.exclusions.keys()) {
    const std::pair<int, int> pair = std::minmax(static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu));
    if (!bonded.count(pair)) pairs.push_back(pair);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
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

std::string data_file(const SceneSpec& scene, const System& sys, const AtomTypes& atoms, const BondTypes& bonds,
                      const std::vector<std::pair<int, int>>& exclusions) {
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
      << s.size() << " atoms\n" << sys.bonds.size() + exclusions.size() << " bonds\n" << atoms.radius.size()
      << " atom types\n" << bonds.coefficients.size() + (exclusions.empty() ? 0 : 1) << " bond types\n\n";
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
  for (std::size_t k = 0; k < exclusions.size(); ++k)
    out << sys.bonds.size() + k + 1 << " " << bonds.coefficients.size() + 1 << " " << exclusions[k].first + 1 << " "
        << exclusions[k].second + 1 << "\n";
  return out.str();
}

/// The displacement and velocity over `velocity` of a motion reaching its velocity over
/// `ramp` [s] (tangle's ramp S(x) = 3x^2 - 2x^3, design §5), as formulas of LAMMPS' `time`.
std::pair<std::string, std::string> ramp_formulas(double ramp) {
  if (!(ramp > 0)) return {"time", "1"};
  const std::string T = num(ramp);
  return {format("(time<%s)*%s*((time/%s)^3-0.5*(time/%s)^4)+(time>=%s)*(time-0.5*%s)", T.c_str(), T.c_str(), T.c_str(),
                 T.c_str(), T.c_str(), T.c_str()),
          format("(time<%s)*(3*(time/%s)^2-2*(time/%s)^3)+(time>=%s)", T.c_str(), T.c_str(), T.c_str(), T.c_str())};
}

/// `variable` lines of a motion along x, y and z, named PREFIX{x,y,z}_ID: velocity times `formula`
/// (a displacement or a speed factor of ramp_formulas), "0" along an axis it does not move on.
std::string motion_variables(const std::string& prefix, const std::string& id, const Vec3& velocity,
                             const std::string& formula) {
  std::ostringstream out;
  for (int a = 0; a < 3; ++a)
    out << "variable " << prefix << "xyz"[a] << "_" << id << " equal \""
        << (velocity[a] == 0 ? "0" : num(velocity[a]) + "*(" + formula + ")") << "\"\n";
  return out.str();
}

/// The prescribed motion of one group: its velocity reached over its ramp, as `fix move
/// variable` displacement and velocity formulas of the simulated time.
std::string group_motion(const GroupSpec& g, const std::string& id) {
  const auto [disp, speed] = ramp_formulas(g.ramp_time);
  const Vec3 v = g.motion == GroupSpec::Motion::Velocity ? g.velocity : Vec3::Zero();
  return motion_variables("d", id, v, disp) + motion_variables("v", id, v, speed) + "fix move_" + id + " " + id +
         " move variable v_dx_" + id + " v_dy_" + id + " v_dz_" + id + " v_vx_" + id + " v_vy_" + id + " v_vz_" + id +
         "\n";
}

/// A rod of the deck where the run has it, how it moves (at `velocity` reached over `ramp`, or
/// not at all), and the claw ('A' or 'B', 0 for none) whose force sums its contact forces (the
/// fixes then store them per atom).
struct DeckRod {
  RodSpec rod;
  Vec3 velocity = Vec3::Zero();
  double ramp = 0;
  char claw = 0;
};

/// The boundaries of the deck: the walls and rods the run has when the deck's run starts.
struct DeckBoundaries {
  std::vector<WallSpec> walls;
  std::vector<DeckRod> rods;
};

/// The boundaries of a scene as it is built.
DeckBoundaries scene_boundaries(const ModelSpec& spec) {
  DeckBoundaries b{spec.walls, {}};
  for (const RodSpec& r : spec.rods) b.rods.push_back({r});
  return b;
}

/// The atom types a boundary's fixes act on: all of them in one fix when there is one type, each
/// type in its own fix otherwise (the contact coefficients depend on the sphere radius). Pairs
/// of (group, suffix of the fix ID).
std::vector<std::pair<std::string, std::string>> type_groups(const AtomTypes& atoms) {
  if (atoms.radius.size() == 1) return {{"all", ""}};
  std::vector<std::pair<std::string, std::string>> groups;
  for (std::size_t t = 0; t < atoms.radius.size(); ++t)
    groups.push_back({"type_" + std::to_string(t + 1), "_t" + std::to_string(t + 1)});
  return groups;
}

/// One wall: an axis-aligned plane as `fix wall/gran`, any other as a plane region; a fix per
/// atom type.
std::string wall_fixes(const WallSpec& w, const ModelSpec& spec, const AtomTypes& atoms) {
  const Vec3 n = w.normal.normalized();
  const std::string id = lammps_id(w.name);
  int axis = -1;
  for (int a = 0; a < 3; ++a)
    if (std::abs(std::abs(n[a]) - 1) < 1e-15) axis = a;
  std::string out;
  if (axis < 0)
    out = "region wall_" + id + " plane " + num(w.point.x()) + " " + num(w.point.y()) + " " + num(w.point.z()) + " " +
          num(n.x()) + " " + num(n.y()) + " " + num(n.z()) + " side in units box\n";
  const auto groups = type_groups(atoms);
  for (std::size_t t = 0; t < groups.size(); ++t) {
    // A plane is a sphere of infinite radius: R_eff = r.
    const std::string model = "granular " + spec.law + " " + num(lammps_normal_coefficient(spec, atoms.radius[t])) +
                              " " + granular_rest(spec);
    const std::string fix = "fix wall_" + id + groups[t].second + " " + groups[t].first;
    if (axis >= 0)
      out += fix + " wall/gran " + model + " " + std::string(1, "xyz"[axis]) + "plane " +
             (n[axis] > 0 ? num(w.point[axis]) + " NULL" : "NULL " + num(w.point[axis])) + "\n";
    else
      out += fix + " wall/gran/region " + model + " region wall_" + id + "\n";
  }
  return out;
}

/// The ID of a rod's fix on the atoms of a type group (its suffix), on its side or its rounded end.
std::string rod_fix_id(const DeckRod& r, const std::string& type_suffix, bool end) {
  return "rod_" + lammps_id(r.rod.name) + type_suffix + (end ? "_end" : "");
}

/// The IDs of all the fixes of a rod.
std::vector<std::string> rod_fix_ids(const DeckRod& r, const AtomTypes& atoms) {
  std::vector<std::string> ids;
  for (const auto& group : type_groups(atoms)) {
    ids.push_back(rod_fix_id(r, group.second, false));
    if (std::isfinite(r.rod.bottom)) ids.push_back(rod_fix_id(r, group.second, true));
  }
  return ids;
}

/// LAMMPS granular normal coefficient for a sphere of radius r on a rod's side of radius R.
/// LAMMPS takes a cylinder's curvature radius as 2R, so its R_eff is R_L = 2 r R / (r + 2 R)
/// where tangle's is R_t = r R / (r + R): hertz k_n sqrt(R_L) = K_n / (2 sqrt(R_t)) gives
/// k_n = K_n / (2 sqrt(R_t R_L)); hooke k_n = K_n.
double lammps_rod_coefficient(const ModelSpec& spec, double r, double R) {
  const double tangle_r_eff = r * R / (r + R), lammps_r_eff = 2 * r * R / (r + 2 * R);
  return spec.law == "hertz" ? spec.normal_stiffness / (2 * std::sqrt(tangle_r_eff * lammps_r_eff))
                             : spec.normal_stiffness;
}

/// One rod, the spheres outside it: a vertical cylinder region (infinite, or above the centre
/// z_b of a rounded end) and for a rounded end a sphere region of the rod's radius at z_b, each
/// its own fix per atom type (LAMMPS gives a moving union of regions no velocity at its
/// contacts), moved as the deck's rod moves.
std::string rod_fixes(const DeckRod& r, const ModelSpec& spec, const AtomTypes& atoms) {
  const std::string region = "rod_" + lammps_id(r.rod.name);
  const RodSpec& rod = r.rod;
  std::ostringstream out;
  std::string move;
  if (r.velocity.squaredNorm() > 0) {
    out << motion_variables("d", region, r.velocity, ramp_formulas(r.ramp).first);
    move = " move v_dx_" + region + " v_dy_" + region + " v_dz_" + region;
  }
  const bool rounded = std::isfinite(rod.bottom);
  out << "region " << region << " cylinder z " << num(rod.x) << " " << num(rod.y) << " " << num(rod.radius) << " "
      << (rounded ? num(rod.bottom) : "INF") << " INF side out" << move << " units box\n";
  if (rounded)
    out << "region " << region << "_end sphere " << num(rod.x) << " " << num(rod.y) << " " << num(rod.bottom) << " "
        << num(rod.radius) << " side out" << move << " units box\n";
  const auto groups = type_groups(atoms);
  for (std::size_t t = 0; t < groups.size(); ++t) {
    const double radius = atoms.radius[t];
    const std::string rest = " " + granular_rest(spec) + " region ", stored = r.claw ? " contacts" : "";
    out << "fix " << rod_fix_id(r, groups[t].second, false) << " " << groups[t].first << " wall/gran/region granular "
        << spec.law << " " << num(lammps_rod_coefficient(spec, radius, rod.radius)) << rest << region << stored << "\n";
    if (rounded)
      out << "fix " << rod_fix_id(r, groups[t].second, true) << " " << groups[t].first << " wall/gran/region granular "
          << spec.law << " " << num(lammps_normal_coefficient(spec, radius * rod.radius / (radius + rod.radius)))
          << rest << region << "_end" << stored << "\n";
  }
  return out.str();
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

/// The bundle pull's series: the claws' separation growth u and strain u / L0, each claw's x
/// force on the spheres (the sum over its rods of the contacts' forces the rod fixes store per
/// atom), F = (claw B - claw A) / 2, under bundle_force.csv's names.
std::string bundle_outputs(const BundleSpec& b, const DeckBoundaries& boundaries, const AtomTypes& atoms, long every) {
  std::ostringstream out;
  for (const char claw : {'A', 'B'}) {
    std::string sum;
    int columns = 0;
    out << "compute claw_" << claw << " all reduce sum";
    for (const DeckRod& r : boundaries.rods)
      if (r.claw == claw)
        for (const std::string& id : rod_fix_ids(r, atoms)) {
          out << " f_" << id << "[2]";
          sum += (sum.empty() ? "c_claw_" : "+c_claw_") + std::string(1, claw) + "[" + std::to_string(++columns) + "]";
        }
    out << "\nvariable claw_" << claw << "_N equal \"" << sum << "\"\n";
  }
  const std::string disp = ramp_formulas(b.pull_ramp_time()).first;
  out << "variable separation_m equal \"" << num(b.pull_speed) << "*(" << disp << ")\"\n"
      << "variable strain equal \"v_separation_m/" << num(b.claw_separation) << "\"\n"
      << "variable force_N equal \"0.5*(v_claw_B_N-v_claw_A_N)\"\n"
      << "fix bundle_series all ave/time " << every << " 1 " << every
      << " v_strain v_separation_m v_force_N v_claw_A_N v_claw_B_N v_kinetic_energy_J v_time_s file "
      << kLammpsBundleSeries
      << " title1 \"# tangle bundle pull series\" title2 \"# step strain separation_m force_N claw_A_N claw_B_N "
         "kinetic_energy_J time_s\"\n";
  return out.str();
}

/// The steps of the run and between rows of its series: the pair test's or the bundle pull's
/// sample interval, or at most 2000 rows.
void run_length(const SceneSpec& scene, LammpsDeck& deck) {
  const ValueTable* pair = scene.table("pair_test");
  const ValueTable* bundle = scene.table("bundle_test");
  double duration = protocol_of(scene).extent(scene).time, sample = 0;
  if (pair) {
    const ShapeSpec& shape = scene.shapes.at(pair->text("shape"));
    const double l = find_shape_kind(shape.kind)->reference_length(shape.values);
    sample = pair->number("sample_extension") * l / (2 * pair->number("pull_speed"));
  } else if (bundle) {
    const BundleSpec b(*bundle);
    duration = b.pull_time();  // the pull alone
    sample = b.sample_strain * b.claw_separation / b.pull_speed;
  }
  deck.steps = std::max(1L, std::lround(duration / deck.time_step));
  deck.sample_every = sample > 0 ? std::max(1L, std::lround(sample / deck.time_step)) : std::max(1L, deck.steps / 2000);
}

/// The approximations and choices the deck's header states.
std::vector<std::string> deck_notes(const SceneSpec& scene, const ModelSpec& spec, const BondTypes& bonds,
                                    std::size_t exclusion_bonds, const DeckBoundaries& boundaries) {
  std::vector<std::string> notes;
  for (const DeckRod& r : boundaries.rods)
    if (std::isfinite(r.rod.bottom)) {
      notes.push_back("a rod's rounded end is a sphere region beside the rod's cylinder, each its own fix: a sphere "
                      "touching the rod within about sqrt(2 (r + R) delta) of the end's centre height touches both");
      break;
    }
  if (bonds.anisotropic)
    notes.push_back("bpm/rotational has one bending stiffness: k_b is tangle's k_b1 = E I1 / s (bending in the "
                    "backbone's plane); bending out of the plane (k_b2 = E I2 / s) is as stiff in LAMMPS");
  if (scene.table("solver")->text("kind") == "quasistatic")
    notes.push_back("the scene asks for the quasi-static path: the deck runs the explicit path's dynamics");
  if (exclusion_bonds > 0)
    notes.push_back(std::to_string(exclusion_bonds) + " pairs of spheres of one particle that overlap as built are "
                    "joined by bonds of zero stiffness, which keep them out of contact as tangle does");
  if (!spec.self_contact)
    notes.push_back("no contact within a particle (contact.self_contact = false): neigh_modify exclude "
                    "molecule/intra");
  if (scene.table("bundle_test"))
    notes.push_back("the pull starts from the pile state's positions, rotations and velocities; its contacts' "
                    "friction springs start at zero (LAMMPS reads no contact history from a script)");
  return notes;
}

/// The header, the system's settings, the bonds and the contacts between spheres.
std::string model_commands(const SceneSpec& scene, const ModelSpec& spec, const LammpsDeck& deck,
                           const AtomTypes& atoms, const BondTypes& bonds, bool exclusion_bonds, double skin) {
  double r_max = 0;
  for (double r : atoms.radius) r_max = std::max(r_max, r);
  std::ostringstream in;
  in << "# LAMMPS input (BPM and GRANULAR packages): scene '" << scene.name << "' from " << scene.source
     << ", exported by tangle " TANGLE_VERSION " (docs/design.md section 10).\n"
     << "# Run in this folder: lmp -in in.tangle (or mpirun -np N lmp -in in.tangle).\n"
     << "# Same spheres, masses (solver.mass_scale included), bonds, contacts, boundaries, motions and time step\n"
     << "# as tangle's explicit path; series in tangle's column names: " << kLammpsDynamicsSeries
     << (scene.table("pair_test")     ? std::string(", ") + kLammpsPairSeries
         : scene.table("bundle_test") ? std::string(", ") + kLammpsBundleSeries
                                      : std::string())
     << ".\n";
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
  if (exclusion_bonds)
    in << "# Spheres of one particle that overlap as built are kept out of contact as the ends of a bond of zero "
          "stiffness.\nbond_coeff "
       << bonds.coefficients.size() + 1 << " 0.0 0.0 0.0 0.0 1.0 1.0 1.0 1.0 0.0 0.0 0.0 0.0\n";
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
                            const AtomTypes& atoms, const DeckBoundaries& boundaries, std::vector<std::string>& ids) {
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
  if (atoms.radius.size() > 1 && !(boundaries.walls.empty() && boundaries.rods.empty()))
    for (std::size_t t = 0; t < atoms.radius.size(); ++t) in << "group type_" << t + 1 << " type " << t + 1 << "\n";
  for (const WallSpec& w : boundaries.walls) in << wall_fixes(w, spec, atoms);
  for (const DeckRod& r : boundaries.rods) in << rod_fixes(r, spec, atoms);
  return in.str();
}

/// The clawed pile a bundle deck pulls: `path` read into the built system and its model. The
/// deck's boundaries are the pull's: the floor, and the claws' rods where the claws stage left
/// them, moving apart along x at pull_speed / 2 each over the pull's ramp (the side walls are
/// removed).
DeckBoundaries read_clawed_pile(const SceneSpec& scene, const std::string& path, System& system, Model& model) {
  read_clawed_pile_state(path, system, model, "a bundle deck");
  const BundleSpec b(*scene.table("bundle_test"));
  const BoundaryTerm& term = *model.boundary_contacts();
  const BundleBoundaries roles(term);
  const auto& all = term.boundaries();
  const Wall& floor = dynamic_cast<const Wall&>(*all[roles.floor]);
  DeckBoundaries deck{{{floor.name(), floor.point(), floor.normal()}}, {}};
  const double ramp = b.pull_ramp_time();
  struct Claw {
    const std::vector<std::size_t>* rods;
    double sign;
    char name;
  };
  for (const Claw& claw : {Claw{&roles.claw_a, -1.0, 'A'}, Claw{&roles.claw_b, 1.0, 'B'}})
    for (std::size_t k : *claw.rods) {
      const Rod& rod = dynamic_cast<const Rod&>(*all[k]);
      deck.rods.push_back({{rod.name(), rod.axis().x(), rod.axis().y(), rod.radius(), rod.bottom()},
                           Vec3(0.5 * claw.sign * b.pull_speed, 0, 0), ramp, claw.name});
    }
  return deck;
}

/// Puts every sphere where the pile has it: `set atom` lines of position, velocity, angular
/// velocity and rotation. LAMMPS measures a bond's deformation from the identity rotation its
/// spheres have when the bond's reference is recorded (as built), so a sphere's LAMMPS rotation
/// is its rotation since it was built, q q0^-1.
std::string pile_commands(const Spheres& pile, const std::vector<Quat>& built_rotations) {
  std::ostringstream out;
  out << "# The pile state, sphere by sphere: position, velocity, angular velocity, rotation since built.\n";
  for (std::size_t i = 0; i < pile.size(); ++i) {
    const Eigen::AngleAxisd turn(pile.q[i] * built_rotations[i].conjugate());
    const Vec3 axis = turn.angle() > 0 ? turn.axis() : Vec3::UnitZ();
    const Vec3 &x = pile.x[i], &v = pile.v[i], &w = pile.omega[i];
    out << "set atom " << i + 1 << " x " << num(x.x()) << " y " << num(x.y()) << " z " << num(x.z()) << " vx "
        << num(v.x()) << " vy " << num(v.y()) << " vz " << num(v.z()) << " omega " << num(w.x()) << " " << num(w.y())
        << " " << num(w.z()) << " quat " << num(axis.x()) << " " << num(axis.y()) << " " << num(axis.z()) << " "
        << num(turn.angle() * 180 / M_PI) << "\n";
  }
  return out.str();
}

}  // namespace

LammpsDeck lammps_deck(const SceneSpec& scene, const std::string& pile_state) {
  const ValueTable* bundle = scene.table("bundle_test");
  if (bundle && pile_state.empty())
    throw scene.error("bundle_test",
                      "a bundle deck pulls a clawed pile: pour it and drive in the claws with tangle run, then export "
                      "with --from DIR/clawed.state (LAMMPS does not evaluate the stages' settle criteria)");
  if (!bundle && !pile_state.empty())
    throw InputError("--from " + pile_state + ": only a bundle scene's deck starts from a pile state");
  BuiltScene built = build_run_system(scene);
  const ModelSpec spec = model_spec(scene);
  refuse_what_lammps_cannot_express(scene);
  const AtomTypes atoms(built.system.spheres);
  const BondTypes bonds(built.system.bonds);
  LammpsDeck deck;
  const std::vector<std::pair<int, int>> exclusions = unbonded_exclusions(built.system, spec);
  deck.data = data_file(scene, built.system, atoms, bonds, exclusions);  // as built: the bonds' reference
  const std::vector<Quat> built_rotations = built.system.spheres.q;
  const std::unique_ptr<Model> model = assemble_run_model(scene, built.system);
  deck.time_step = explicit_time_step(scene, built, *model);
  const DeckBoundaries boundaries =
      bundle ? read_clawed_pile(scene, pile_state, built.system, *model) : scene_boundaries(spec);
  run_length(scene, deck);
  deck.notes = deck_notes(scene, spec, bonds, exclusions.size(), boundaries);
  std::vector<std::string> group_ids;
  deck.input = model_commands(scene, spec, deck, atoms, bonds, !exclusions.empty(), model->skin());
  if (bundle) {
    deck.pile = pile_commands(built.system.spheres, built_rotations);
    deck.input += "# Bonds record their stress-free reference (the pile as built) at the first run's setup; then the "
                  "spheres go where the pile state has them.\nrun 0\ninclude " +
                  std::string(kLammpsPileFile) + "\n\n";
  }
  deck.input += motion_commands(scene, spec, built, atoms, boundaries, group_ids);  // fills group_ids
  deck.input += "\n" + outputs(scene, group_ids, deck.sample_every);
  if (bundle) deck.input += bundle_outputs(BundleSpec(*bundle), boundaries, atoms, deck.sample_every);
  deck.input += "thermo " + std::to_string(deck.sample_every * 10) +
                "\nthermo_style custom step time ke v_kinetic_energy_J\nrun " + std::to_string(deck.steps) + "\n";
  return deck;
}

LammpsDeck export_lammps(const SceneSpec& scene, const std::string& dir, const std::string& pile_state) {
  const LammpsDeck deck = lammps_deck(scene, pile_state);
  ensure_directory(dir);
  write_file_atomically(dir + "/tangle.data", deck.data);
  if (!deck.pile.empty()) write_file_atomically(dir + "/" + kLammpsPileFile, deck.pile);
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
