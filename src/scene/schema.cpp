// The table of scene keys and the key reference generated from it.
#include "src/scene/schema.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tangle::schema {
namespace {

constexpr double kInf = HUGE_VAL;

Bound open(double v) { return {v, false}; }
Bound closed(double v) { return {v, true}; }

// Small builders keep the table below readable.
Key flt(std::string section, std::string name, std::string def, std::string unit, std::string doc) {
  Key k;
  k.section = std::move(section);
  k.name = std::move(name);
  k.type = Type::Float;
  if (def.empty()) {
    k.presence = Presence::Required;
  } else {
    k.default_toml = std::move(def);
  }
  k.unit = std::move(unit);
  k.doc = std::move(doc);
  return k;
}

Key of_type(Type type, std::string section, std::string name, std::string def, std::string unit,
            std::string doc) {
  Key k = flt(std::move(section), std::move(name), std::move(def), std::move(unit), std::move(doc));
  k.type = type;
  return k;
}

Key enm(std::string section, std::string name, std::vector<std::string> choices, std::string def,
        std::string doc) {
  Key k = of_type(Type::Enum, std::move(section), std::move(name), std::move(def), "", std::move(doc));
  k.choices = std::move(choices);
  return k;
}

Key derived(Key k, std::string what) {
  k.presence = Presence::Derived;
  k.default_toml.clear();
  k.default_doc = std::move(what);
  return k;
}

Key optional(Key k, std::string what) {
  k.presence = Presence::Optional;
  k.default_toml.clear();
  k.default_doc = std::move(what);
  return k;
}

Key bounded(Key k, std::optional<Bound> min, std::optional<Bound> max = std::nullopt) {
  k.min = min;
  k.max = max;
  return k;
}

Key when(Key k, std::string key, std::vector<std::string> values) {
  k.when_key = std::move(key);
  k.when_values = std::move(values);
  return k;
}

std::vector<Section> make_sections() {
  return {
      {"scene", Layout::Table, true, "General information about the scene."},
      {"materials", Layout::NamedTables, false,
       "Elastic materials, one table `[materials.NAME]` each; shapes refer to them by name."},
      {"shapes", Layout::NamedTables, false,
       "Particle shapes, one table `[shapes.NAME]` each: the backbone (a staple, a straight rod or "
       "an arbitrary polyline in the particle frame), its discretisation into spheres and the wire "
       "section of the bonds. A key that does not apply to the shape's kind or section is an error."},
      {"particles", Layout::ArrayOfTables, false,
       "Placed particles, one `[[particles]]` entry each: a shape moved to a position and rotated."},
      {"groups", Layout::ArrayOfTables, false,
       "Named sets of spheres with a boundary condition, one `[[groups]]` entry each. A group "
       "takes the spheres of its particles that lie in its box (when a box is given); a group "
       "that selects no sphere is an error."},
      {"contact", Layout::Table, true,
       "Contact law between spheres of different particles (and self-contact), walls and rods."},
      {"gravity", Layout::Table, false,
       "Gravity. Without this section the scene has no gravity term."},
      {"walls", Layout::ArrayOfTables, false,
       "Planar walls, one `[[walls]]` entry each; spheres stay on the side the normal points to."},
      {"rods", Layout::ArrayOfTables, false,
       "Vertical cylindrical rods (axis along z), one `[[rods]]` entry each."},
      {"output", Layout::Table, true, "What a run writes and where."},
      {"pair_test", Layout::Table, false,
       "The pair-strength protocol: three staples of one shape latched like chain links "
       "(A, B, C along x), the far leg and far half crown of A and C clamped and pulled apart. "
       "It places its own particles and groups: a scene with [pair_test] has no [[particles]] "
       "or [[groups]]."},
      {"solver", Layout::Table, true, "The solution path and its settings."},
  };
}

std::vector<Key> make_keys() {
  const std::vector<std::string> rect = {"rectangle"}, circ = {"circle"};
  return {
      of_type(Type::String, "scene", "name", "\"scene\"", "", "Name of the scene, used in outputs."),

      bounded(flt("materials", "young_modulus", "", "Pa", "Young's modulus E."), open(0)),
      bounded(flt("materials", "poisson_ratio", "", "-", "Poisson's ratio nu."), open(-1), open(0.5)),
      bounded(flt("materials", "density", "", "kg/m^3", "Mass density rho."), open(0)),

      enm("shapes", "kind", {"staple", "rod", "polyline"}, "", "Backbone of the shape."),
      derived(of_type(Type::String, "shapes", "material", "", "", "Name of the shape's material."),
              "the only material, when exactly one is defined"),
      when(bounded(flt("shapes", "crown", "12.27e-3", "m", "Crown length l of the staple."), open(0)),
           "kind", {"staple"}),
      when(bounded(flt("shapes", "legs", "5.78e-3", "m", "Leg length w of the staple."), open(0)),
           "kind", {"staple"}),
      when(bounded(flt("shapes", "theta", "90.0", "deg",
                       "Crown-leg angle theta (below 90 closes the U, above 90 opens it)."),
                   open(0), open(180)),
           "kind", {"staple"}),
      when(bounded(flt("shapes", "length", "10e-3", "m", "Length of the straight rod (along x, centred on the particle-frame origin)."), open(0)),
           "kind", {"rod"}),
      when(of_type(Type::Vec3List, "shapes", "points", "", "m",
                   "Vertices of the polyline in the particle frame, [[x, y, z], ...]; at least 2, "
                   "no zero-length segment."),
           "kind", {"polyline"}),
      bounded(flt("shapes", "sphere_diameter", "0.45e-3", "m", "Sphere diameter d."), open(0)),
      derived(bounded(flt("shapes", "spacing", "", "m",
                          "Largest sphere spacing s along the backbone; at most sphere_diameter."),
                      open(0)),
              "sphere_diameter"),
      enm("shapes", "section", {"rectangle", "circle"}, "\"rectangle\"", "Wire cross-section of the bonds."),
      when(bounded(flt("shapes", "wire_width", "0.48e-3", "m",
                       "Rectangle side along the shape's plane normal (section axis e1)."),
                   open(0)),
           "section", rect),
      when(bounded(flt("shapes", "wire_thickness", "0.43e-3", "m",
                       "Rectangle side in the shape's plane (section axis e2)."),
                   open(0)),
           "section", rect),
      when(bounded(flt("shapes", "wire_diameter", "0.45e-3", "m", "Diameter of the circular wire."), open(0)),
           "section", circ),
      bounded(flt("shapes", "yield_stress", "0.0", "Pa",
                  "Yield stress sigma_y of the bending plastic hinge; 0 = elastic bending."),
              closed(0)),

      derived(of_type(Type::String, "particles", "name", "", "", "Unique name of the particle."),
              "\"p0\", \"p1\", ... by position in the file"),
      of_type(Type::String, "particles", "shape", "", "", "Name of the particle's shape."),
      of_type(Type::Vec3, "particles", "position", "[0.0, 0.0, 0.0]", "m",
              "Position of the particle-frame origin in the world."),
      of_type(Type::Vec3, "particles", "rotation", "[0.0, 0.0, 0.0]", "deg",
              "Rotation vector (axis times angle) from the particle frame to the world."),

      of_type(Type::String, "groups", "name", "", "", "Unique name of the group."),
      optional(of_type(Type::StringList, "groups", "particles", "", "", "Names of the group's particles."),
               "all particles"),
      optional(of_type(Type::Vec3, "groups", "box_min", "", "m",
                       "Lower corner of the world box the spheres must lie in at build time "
                       "(with box_max)."),
               "no box"),
      optional(of_type(Type::Vec3, "groups", "box_max", "", "m",
                       "Upper corner of the world box (with box_min)."),
               "no box"),
      enm("groups", "motion", {"clamp", "velocity"}, "\"clamp\"",
          "Boundary condition: clamp (all 6 DOF fixed) or a prescribed velocity."),
      when(of_type(Type::Vec3, "groups", "velocity", "", "m/s", "Prescribed velocity of the group."),
           "motion", {"velocity"}),
      when(bounded(flt("groups", "ramp_time", "0.0", "s",
                       "The velocity is reached smoothly (S-curve) over this time; 0 = at once."),
                   closed(0)),
           "motion", {"velocity"}),

      enm("contact", "law", {"hertz", "hooke"}, "\"hertz\"",
          "Normal law: hertz, F = K_n delta^(3/2) / sqrt(d_eff); hooke, F = K_n delta."),
      bounded(flt("contact", "normal_stiffness", "1e5", "N/m", "Normal stiffness K_n."), open(0)),
      bounded(flt("contact", "tangential_ratio", "0.2857142857142857", "-",
                  "Tangential spring stiffness over the normal one, k_t / K_n."),
              open(0)),
      bounded(flt("contact", "friction", "0.3", "-", "Coulomb friction coefficient mu (0 = frictionless)."),
              closed(0)),
      bounded(flt("contact", "restitution", "0.5", "-",
                  "Coefficient of restitution e of the normal damping (explicit path only)."),
              open(0), closed(1)),
      of_type(Type::Bool, "contact", "self_contact", "true", "",
              "Contact between spheres of one particle that do not touch in the stress-free shape."),

      of_type(Type::Vec3, "gravity", "acceleration", "", "m/s^2", "Gravitational acceleration [gx, gy, gz]."),

      derived(of_type(Type::String, "walls", "name", "", "", "Unique name of the wall."),
              "\"wall0\", \"wall1\", ... by position in the file"),
      of_type(Type::Vec3, "walls", "point", "", "m", "A point of the wall's plane."),
      of_type(Type::Vec3, "walls", "normal", "", "-",
              "Normal pointing to the free side; not zero, normalised by the loader."),

      derived(of_type(Type::String, "rods", "name", "", "", "Unique name of the rod."),
              "\"rod0\", \"rod1\", ... by position in the file"),
      flt("rods", "x", "", "m", "x of the rod's vertical axis."),
      flt("rods", "y", "", "m", "y of the rod's vertical axis."),
      bounded(flt("rods", "radius", "0.5e-3", "m", "Radius of the rod."), open(0)),

      of_type(Type::String, "output", "directory", "\"out\"", "",
              "Directory of the run's results (`tangle run --out` overrides it)."),
      of_type(Type::Bool, "output", "vtk", "true", "", "Write VTK snapshots."),
      of_type(Type::Bool, "output", "plots", "true", "", "Draw plots of the results."),
      bounded(of_type(Type::Int, "output", "snapshots", "20", "",
                      "VTK snapshots over the run, the first and last included (0 = none)."),
              closed(0)),

      of_type(Type::String, "pair_test", "shape", "", "", "Name of the staple shape of A, B and C."),
      bounded(flt("pair_test", "gap", "0.01", "-", "Gap g between latched staples, as a fraction of d."),
              closed(0), open(1)),
      bounded(flt("pair_test", "pull_speed", "0.05", "m/s", "Speed of each clamp (the separation grows at twice it)."),
              open(0)),
      bounded(flt("pair_test", "max_extension", "1.0", "-", "Largest extension u / l; the test stops there at the latest."),
              open(0)),
      bounded(flt("pair_test", "release_extension", "0.02", "-",
                  "Past the peak, B counts as released after this extension u / l without contact force."),
              open(0)),
      bounded(flt("pair_test", "sample_extension", "1e-3", "-", "Extension u / l between rows of the force series."),
              open(0)),
      bounded(flt("pair_test", "ramp_extension", "0.01", "-",
                  "The pull speed is reached smoothly over this extension u / l (no start-up shock)."),
              closed(0)),

      enm("solver", "kind", {"explicit", "quasistatic"}, "\"explicit\"",
          "Solution path: explicit (velocity-Verlet DEM) or quasistatic (displacement increments, each "
          "an energy minimisation; needs a protocol such as [pair_test])."),
      bounded(flt("solver", "time_step", "0.0", "s", "Time step; 0 = safety times the stable estimate."), closed(0)),
      bounded(flt("solver", "safety", "0.5", "-", "Fraction of the stable time step used when time_step = 0."),
              open(0), closed(1)),
      bounded(flt("solver", "mass_scale", "1.0", "-", "Density scaling: every mass and inertia times this."), open(0)),
      bounded(flt("solver", "local_damping", "0.0", "-", "Cundall local damping coefficient alpha."),
              closed(0), open(1)),
      bounded(flt("solver", "skin", "0.0", "m", "Neighbour-list skin; 0 = a quarter of the smallest sphere diameter."),
              closed(0)),
      bounded(flt("solver", "max_overlap", "0.5", "-",
                  "A run stops with a diagnosis when a contact overlap exceeds this fraction of the sphere "
                  "diameter (at d/2 a leg can pass through a chain of spheres)."),
              open(0)),
      when(enm("solver", "nonlinear", {"newton", "kinsol"}, "\"newton\"",
               "Nonlinear solver of each increment: newton (energy minimisation, CHOLMOD) or kinsol "
               "(SUNDIALS KINSOL with KLU on the same residual and Jacobian)."),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "increment", "1e-3", "-",
                       "First load increment: change of the clamp separation u per increment, over l."),
                   open(0)),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "min_increment", "1e-6", "-",
                       "Smallest increment, over l: a limit point is located to it; an increment that "
                       "fails at this size stops the run with a diagnosis."),
                   open(0)),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "max_increment", "2e-3", "-",
                       "Largest increment, over l (the size grows x1.5 after an easy increment)."),
                   open(0)),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "tolerance", "1e-6", "-",
                       "Residual tolerance of each solve: the largest force (moment) over K_n d (K_n d^2)."),
                   open(0), open(1)),
           "kind", {"quasistatic"}),
      when(bounded(of_type(Type::Int, "solver", "max_iterations", "50", "",
                           "Nonlinear iterations of each solve."),
                   closed(1)),
           "kind", {"quasistatic"}),
      when(bounded(of_type(Type::Int, "solver", "friction_iterations", "20", "",
                           "Solves of the friction-lag fixed point of an increment (the lagged normal forces "
                           "must settle within them)."),
                   closed(1)),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "friction_tolerance", "1e-6", "-",
                       "The friction lag has settled when the friction force it changes, mu times the largest "
                       "change of a lagged normal force, is at most this times K_n d."),
                   open(0), open(1)),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "friction_smoothing", "0.01", "-",
                       "Half-width of the band around the Coulomb cap, over the cap's spring length mu F_n / "
                       "k_t, over which the incremental friction potential turns from sticking to sliding "
                       "with a continuous Hessian (0: the Huber potential itself). Bias of the pair strength "
                       "about 0.15 times this; the lag settles in a few solves instead of cycling at the cap."),
                   closed(0), open(1)),
           "kind", {"quasistatic"}),
      when(bounded(flt("solver", "max_slip", "0.1", "-",
                       "Largest tangential displacement of a loaded frictional contact in one increment, over "
                       "the sphere diameter d: a larger one is retried smaller and the next increment is sized "
                       "to it (the incremental friction potential takes each contact's path in an increment "
                       "as a straight segment)."),
                   open(0)),
           "kind", {"quasistatic"}),
      when(of_type(Type::Bool, "solver", "predictor", "true", "",
                   "Start each increment's minimisation from the last smooth increment's secant (first-order "
                   "continuation) where that moves no sphere by more than a tenth of the jump test's bound "
                   "and lowers the energy; false: from the last equilibrium. The equilibria sought are the same."),
           "kind", {"quasistatic"}),
      when(of_type(Type::Bool, "solver", "cross_check", "false", "",
                   "Verification: before each increment the other nonlinear solver (kinsol for newton, newton for "
                   "kinsol) solves the same increment from the same start and is rolled back; its pair force (the "
                   "force conjugate to the load) is written per increment (cross_check_force_N in increments.csv), "
                   "the strength it gives and the largest gap in the summary. About doubles the run time; the path "
                   "is the chosen solver's."),
           "kind", {"quasistatic"}),
      bounded(flt("solver", "duration", "0.0", "s",
                  "Simulated time of a scene without a protocol (required > 0 there)."),
              closed(0)),
  };
}

std::string number_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << v;
  return s.str();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string Section::key_prefix() const {
  switch (layout) {
    case Layout::Table: return name + ".";
    case Layout::NamedTables: return name + ".*.";
    case Layout::ArrayOfTables: return name + "[].";
  }
  return name + ".";
}

std::string Key::pattern() const {
  const Section* s = find_section(section);
  return (s ? s->key_prefix() : section + ".") + name;
}

std::string Key::type_name() const {
  switch (type) {
    case Type::Float: return "float";
    case Type::Int: return "integer";
    case Type::Bool: return "bool";
    case Type::String: return "string";
    case Type::Vec3: return "vec3";
    case Type::Vec3List: return "list of vec3";
    case Type::StringList: return "list of strings";
    case Type::Enum: {
      std::string s = "enum (";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s + ")";
    }
  }
  return "?";
}

std::string Key::bounds_text() const {
  if (!min && !max) return "";
  std::string s = min ? (min->closed ? "[" : "(") + number_text(min->value) : "(-inf";
  s += ", ";
  s += max ? number_text(max->value) + (max->closed ? "]" : ")") : "inf)";
  return s;
}

std::string Key::default_text() const {
  switch (presence) {
    case Presence::Required: return "required";
    case Presence::Default: return "`" + default_toml + "`";
    case Presence::Derived: return "= " + default_doc;
    case Presence::Optional: return "none: " + default_doc;
  }
  return "";
}

const std::vector<Section>& sections() {
  static const std::vector<Section> s = make_sections();
  return s;
}

const std::vector<Key>& keys() {
  static const std::vector<Key> k = make_keys();
  return k;
}

const Section* find_section(const std::string& name) {
  for (const Section& s : sections())
    if (s.name == name) return &s;
  return nullptr;
}

const Key* find_key(const std::string& section, const std::string& name) {
  for (const Key& k : keys())
    if (k.section == section && k.name == name) return &k;
  return nullptr;
}

std::vector<const Key*> section_keys(const std::string& section) {
  std::vector<const Key*> out;
  for (const Key& k : keys())
    if (k.section == section) out.push_back(&k);
  return out;
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string key_reference_markdown() {
  std::ostringstream md;
  md << "# Scene keys\n\n"
     << "Every key a tangle scene file (TOML) may hold. Generated from `src/scene/schema.cpp` "
        "(`tangle keys` prints it); a test keeps this file equal to the generated text.\n\n"
     << "Units are SI; angles are in degrees. Bounds are intervals: `(` and `)` exclude the bound, "
        "`[` and `]` include it; floats must be finite. An unknown key, a key of the wrong type, a "
        "missing required key or a value out of bounds is an error naming the file, line and column. "
        "Any key can be overridden on the command line with `--set KEY=VALUE` (a TOML value; a bare "
        "word is a string), e.g. `--set shapes.staple.theta=60` or `--set particles[0].position=[0,0,1e-3]`.\n";
  for (const Section& s : sections()) {
    md << "\n## ";
    switch (s.layout) {
      case Layout::Table: md << "`[" << s.name << "]`"; break;
      case Layout::NamedTables: md << "`[" << s.name << ".NAME]`"; break;
      case Layout::ArrayOfTables: md << "`[[" << s.name << "]]`"; break;
    }
    md << "\n\n" << s.doc;
    if (s.layout == Layout::Table && s.defaults_when_absent) md << " The section may be omitted (all defaults).";
    md << "\n\n| key | type | default | unit | bounds | meaning |\n|---|---|---|---|---|---|\n";
    for (const Key* k : section_keys(s.name)) {
      std::string doc = k->doc;
      if (!k->when_key.empty()) {
        doc += " Only for " + k->when_key + " = ";
        for (std::size_t i = 0; i < k->when_values.size(); ++i)
          doc += (i ? " or " : "") + std::string("\"") + k->when_values[i] + "\"";
        doc += ".";
      }
      md << "| `" << k->pattern() << "` | " << k->type_name() << " | " << k->default_text() << " | "
         << (k->unit.empty() ? "" : k->unit) << " | " << k->bounds_text() << " | " << doc << " |\n";
    }
  }
  return md.str();
}

}  // namespace tangle::schema
