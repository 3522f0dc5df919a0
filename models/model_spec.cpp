#include "models/model_spec.hpp"

#include "models/contact_normal.hpp"

namespace tangle {
namespace {

const schema::Schema& model_schema() {
  static const schema::Schema s = [] {
    schema::Schema m;
    add_model_keys(m);
    return m;
  }();
  return s;
}

double default_number(const char* section, const char* key) { return model_schema().key(section, key).default_number(); }

}  // namespace

ModelSpec::ModelSpec()
    : law(model_schema().key("contact", "law").default_string()),
      normal_stiffness(default_number("contact", "normal_stiffness")),
      tangential_ratio(default_number("contact", "tangential_ratio")),
      friction(default_number("contact", "friction")),
      restitution(default_number("contact", "restitution")),
      self_contact(model_schema().key("contact", "self_contact").default_flag()) {}

void add_model_keys(schema::Schema& s) {
  using namespace schema;
  s.add({"contact", Layout::Table, true,
         "Contact law between spheres of different particles (and self-contact), walls and rods."});
  s.add({enm("contact", "law", normal_law_names(), "\"hertz\"",
             "Normal law: hertz, F = K_n delta^(3/2) / sqrt(d_eff); hooke, F = K_n delta."),
         bounded(flt("contact", "normal_stiffness", "1e5", "N/m", "Normal stiffness K_n."), open(0)),
         bounded(flt("contact", "tangential_ratio", "0.2857142857142857", "-",
                     "Tangential spring stiffness over the normal one, k_t / K_n (at most 1: the tangential "
                     "spring of an elastic contact is never stiffer than its normal one)."),
                 open(0), closed(1)),
         bounded(flt("contact", "friction", "0.3", "-", "Coulomb friction coefficient mu (0 = frictionless)."),
                 closed(0)),
         bounded(flt("contact", "restitution", "0.5", "-",
                     "Coefficient of restitution e of the normal damping (explicit path only)."),
                 open(0), closed(1)),
         of_type(Type::Bool, "contact", "self_contact", "true", "",
                 "Contact between spheres of one particle that do not touch in the stress-free shape.")});

  s.add({"gravity", Layout::Table, false, "Gravity. Without this section the scene has no gravity term."});
  s.add(of_type(Type::Vec3, "gravity", "acceleration", "", "m/s^2", "Gravitational acceleration [gx, gy, gz]."));

  s.add({"walls", Layout::ArrayOfTables, false,
         "Planar walls, one `[[walls]]` entry each; spheres stay on the side the normal points to."});
  s.add({named_by_index(of_type(Type::String, "walls", "name", "", "", "Unique name of the wall."), "wall"),
         of_type(Type::Vec3, "walls", "point", "", "m", "A point of the wall's plane."),
         of_type(Type::Vec3, "walls", "normal", "", "-", "Normal pointing to the free side; not zero (normalised).")});

  s.add({"rods", Layout::ArrayOfTables, false,
         "Vertical cylindrical rods (axis along z), one `[[rods]]` entry each: without end above and, given a "
         "`bottom`, ending below in a hemisphere."});
  s.add({named_by_index(of_type(Type::String, "rods", "name", "", "", "Unique name of the rod."), "rod"),
         flt("rods", "x", "", "m", "x of the rod's vertical axis."),
         flt("rods", "y", "", "m", "y of the rod's vertical axis."),
         bounded(flt("rods", "radius", "0.5e-3", "m", "Radius of the rod."), open(0)),
         optional(flt("rods", "bottom", "", "m",
                      "Height z of the centre of the rod's lower end, a hemisphere of the rod's radius."),
                  "infinite below")});
}

ModelSpec model_spec(const SceneSpec& scene) {
  ModelSpec m;
  const ValueTable& c = *scene.table("contact");
  m.law = c.text("law");
  m.normal_stiffness = c.number("normal_stiffness");
  m.tangential_ratio = c.number("tangential_ratio");
  m.friction = c.number("friction");
  m.restitution = c.number("restitution");
  m.self_contact = c.flag("self_contact");
  if (const ValueTable* g = scene.table("gravity")) m.gravity = g->vec("acceleration");
  SceneProblems problems;
  for (const ValueTable& w : scene.entries("walls")) {
    if (w.vec("normal").norm() == 0) problems.add(scene, w.key("normal"), "the wall normal must not be zero", "-");
    m.walls.push_back({w.text("name"), w.vec("point"), w.vec("normal")});
  }
  problems.throw_if_any();
  for (const ValueTable& r : scene.entries("rods")) {
    m.rods.push_back({r.text("name"), r.number("x"), r.number("y"), r.number("radius")});
    if (r.has("bottom")) m.rods.back().bottom = r.number("bottom");
  }
  return m;
}

}  // namespace tangle
