// Scene loading: schema, defaults, overrides, validation messages, resolved TOML, key reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "models/model_spec.hpp"
#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "solvers/explicit_solver.hpp"
#include "solvers/quasistatic_solver.hpp"
#include "src/core/errors.hpp"
#include "src/scene/default_scene.hpp"
#include "src/scene/scene_loader.hpp"
#include "src/scene/schema.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

const std::string kData = TANGLE_TEST_DATA_DIR;  // tests/
const fs::path kRoot = fs::path(kData).parent_path();

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kMinimal = R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850

[shapes.staple]
kind = "staple"

[[particles]]
shape = "staple"

[[particles]]
shape = "staple"
position = [0, 10e-3, 0]
)";

/// The InputError message of loading `text`, or "" when it loads.
std::string load_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    load_scene_text(text, "s.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// Two loaded scenes hold the same values in every entry of every section.
void expect_same(const SceneSpec& a, const SceneSpec& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (const auto& [section, entries] : a.sections) {
    SCOPED_TRACE(section);
    ASSERT_EQ(entries.size(), b.entries(section).size());
    for (std::size_t i = 0; i < entries.size(); ++i) {
      EXPECT_EQ(entries[i].prefix(), b.entries(section)[i].prefix());
      EXPECT_TRUE(entries[i].values() == b.entries(section)[i].values()) << entries[i].prefix();
    }
  }
  EXPECT_EQ(a.particles.size(), b.particles.size());
  EXPECT_EQ(a.groups.size(), b.groups.size());
}

std::vector<fs::path> toml_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// ---------------------------------------------------------------- section

TEST(Section, PaperRectangle) {
  SectionSpec s;  // 0.48 x 0.43 mm
  s.kind = SectionSpec::Kind::Rectangle;
  s.width = 0.48e-3;
  s.thickness = 0.43e-3;
  EXPECT_NEAR(s.area(), 2.064e-7, 1e-12);
  EXPECT_NEAR(s.inertia_e1(), 3.18e-15, 0.005e-15);
  EXPECT_NEAR(s.inertia_e2(), 3.96e-15, 0.005e-15);
  EXPECT_NEAR(s.torsion_constant(), 5.9e-15, 0.05e-15);
  // Saint-Venant's J takes the longer side as a whatever the orientation.
  std::swap(s.width, s.thickness);
  EXPECT_NEAR(s.torsion_constant(), 5.9e-15, 0.05e-15);
  EXPECT_NEAR(s.inertia_e1(), 3.96e-15, 0.005e-15);
}

TEST(Section, SquareTorsionIsSaintVenant) {
  SectionSpec s;
  s.width = s.thickness = 1.0;
  EXPECT_NEAR(s.torsion_constant(), 0.1406, 0.0005);  // the tabulated 0.141 a^4
}

TEST(Section, Circle) {
  SectionSpec s;
  s.kind = SectionSpec::Kind::Circle;
  s.diameter = 2.0;
  const double pi = std::acos(-1.0);
  EXPECT_DOUBLE_EQ(s.area(), pi);
  EXPECT_DOUBLE_EQ(s.inertia_e1(), pi / 4);
  EXPECT_DOUBLE_EQ(s.inertia_e2(), pi / 4);
  EXPECT_DOUBLE_EQ(s.torsion_constant(), pi / 2);
}

// ---------------------------------------------------------------- schema

TEST(Schema, KeysAreUniqueAndDocumented) {
  const schema::Schema& sch = scene_schema();
  std::set<std::string> seen;
  for (const schema::Key& k : sch.keys()) {
    EXPECT_TRUE(seen.insert(k.pattern()).second) << k.pattern();
    EXPECT_NE(sch.find_section(k.section), nullptr) << k.pattern();
    EXPECT_FALSE(k.doc.empty()) << k.pattern();
    if (!k.when_key.empty()) {
      EXPECT_NE(sch.find_key(k.section, k.when_key), nullptr) << k.pattern();
    }
  }
}

// Each default lies within its key's bounds, and each bound is live: the nearest value past it
// (the next integer, or the next double past a closed bound, the bound itself when open) is
// refused, so a bound check that passed everything would fail here.
TEST(Schema, EveryDefaultPassesItsOwnBoundsAndEachBoundRefusesTheValuePastIt) {
  int bounds = 0;
  for (const schema::Key& k : scene_schema().keys()) {
    SCOPED_TRACE(k.pattern());
    if (k.type == schema::Type::Float || k.type == schema::Type::Int) {
      if (k.presence == schema::Presence::Default) {
        EXPECT_EQ(k.bound_problem(k.default_number()), "");
      }
      const bool integer = k.type == schema::Type::Int;
      const double inf = std::numeric_limits<double>::infinity();
      if (k.min && std::isfinite(k.min->value)) {
        const double past = !k.min->closed ? k.min->value : integer ? k.min->value - 1 : std::nextafter(k.min->value, -inf);
        EXPECT_NE(k.bound_problem(past), "") << past;
        // Just inside a bound at 0 is the smallest magnitude a scene admits.
        const double inside = integer              ? std::ceil(k.min->value + !k.min->closed)
                              : k.min->value == 0 ? schema::kSmallestMagnitude
                                                  : std::nextafter(k.min->value, inf);
        EXPECT_EQ(k.bound_problem(inside), "");
        ++bounds;
      }
      if (k.max && std::isfinite(k.max->value)) {
        const double past = !k.max->closed ? k.max->value : integer ? k.max->value + 1 : std::nextafter(k.max->value, inf);
        EXPECT_NE(k.bound_problem(past), "") << past;
        ++bounds;
      }
      EXPECT_NE(k.bound_problem(std::nan("")), "");
    }
    if (k.type == schema::Type::Enum && k.presence == schema::Presence::Default) {
      EXPECT_NE(std::find(k.choices.begin(), k.choices.end(), k.default_string()), k.choices.end());
    }
  }
  EXPECT_GT(bounds, 20);
}

TEST(Schema, ADuplicateKeyIsRefused) {
  schema::Schema sch;
  sch.add({"contact", schema::Layout::Table, true, "doc"});
  sch.add(schema::flt("contact", "friction", "0.3", "-", "doc"));
  EXPECT_THROW(sch.add(schema::flt("contact", "friction", "0.5", "-", "again")), InvariantError);
  EXPECT_THROW(sch.add(schema::flt("nowhere", "key", "1", "-", "doc")), InvariantError);
  EXPECT_THROW(sch.add(schema::Section{"contact", schema::Layout::Table, true, "again"}), InvariantError);
}

TEST(Schema, OptionsTakeTheirDefaultsFromTheKeys) {
  // A scene that gives nothing optional reads the same values the C++ settings default to.
  // The scene's values alone (no protocol to step: parsed, not completed).
  const SceneSpec s = parse_scene_text(kMinimal, "s.toml", scene_schema(), {"solver.kind=quasistatic"});
  const ModelSpec read = model_spec(s), plain;
  EXPECT_EQ(read.law, plain.law);
  EXPECT_EQ(read.normal_stiffness, plain.normal_stiffness);
  EXPECT_EQ(read.tangential_ratio, plain.tangential_ratio);
  EXPECT_EQ(read.friction, plain.friction);
  EXPECT_EQ(read.restitution, plain.restitution);
  EXPECT_EQ(read.self_contact, plain.self_contact);
  const ExplicitOptions e = explicit_options(*s.table("solver")), ep;
  EXPECT_EQ(e.time_step, ep.time_step);
  EXPECT_EQ(e.safety, ep.safety);
  EXPECT_EQ(e.local_damping, ep.local_damping);
  EXPECT_EQ(s.table("solver")->number("skin"), ModelSpec().skin);  // the model's skin comes from the solver's key
  const QuasiStaticOptions q = quasistatic_options(*s.table("solver"), 1.0), qp;
  EXPECT_EQ(q.increment, qp.increment);
  EXPECT_EQ(q.min_increment, qp.min_increment);
  EXPECT_EQ(q.max_increment, qp.max_increment);
  EXPECT_EQ(q.tolerance, qp.tolerance);
  EXPECT_EQ(q.max_iterations, qp.max_iterations);
  EXPECT_EQ(q.friction_iterations, qp.friction_iterations);
  EXPECT_EQ(q.friction_tolerance, qp.friction_tolerance);
  EXPECT_EQ(q.friction_smoothing, qp.friction_smoothing);
  EXPECT_EQ(q.predictor, qp.predictor);
  EXPECT_EQ(q.cross_check, qp.cross_check);
  EXPECT_EQ(q.max_slip, qp.max_slip);
  EXPECT_TRUE(qp.problems().empty());
  EXPECT_TRUE(ep.problems().empty());
}

TEST(Schema, OptionsNameTheirKeyWhenOutOfBounds) {
  QuasiStaticOptions q;
  q.tolerance = 2;
  q.min_increment = 1;
  const std::vector<OptionProblem> p = q.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].text(), "key 'solver.tolerance' = 2: must be in (0, 1) [-]");
  EXPECT_EQ(p[1].text(), "key 'solver.min_increment' = 1: must not exceed solver.increment = 0.001 [-]");
  ExplicitOptions e;
  e.safety = 0;
  EXPECT_THROW(e.validate(), InputError);
}

TEST(Schema, KeyReferenceIsUpToDate) {
  const fs::path doc = kRoot / "docs" / "scene-keys.md";
  const std::string generated = scene_schema().key_reference_markdown();
  if (read_file(doc) != generated) {
    std::ofstream("scene-keys.md.generated") << generated;
    FAIL() << doc << " is out of date: regenerate it with `tangle keys > docs/scene-keys.md` "
           << "(the generated text is in scene-keys.md.generated of the test's working directory)";
  }
}

TEST(Schema, KeyReferenceListsEveryKey) {
  const std::string md = scene_schema().key_reference_markdown();
  for (const schema::Key& k : scene_schema().keys()) EXPECT_NE(md.find("`" + k.pattern() + "`"), std::string::npos) << k.pattern();
}

TEST(Schema, ClosestName) {
  EXPECT_EQ(schema::closest("thetta", {"theta", "legs", "crown"}), "theta");
  EXPECT_EQ(schema::closest("young_modulous", {"young_modulus", "density"}), "young_modulus");
  EXPECT_EQ(schema::closest("zzz", {"theta", "legs"}), "");
}

// ---------------------------------------------------------------- defaults and resolution

TEST(SceneLoader, DefaultsFilled) {
  const SceneSpec s = load_scene_text(std::string(kMinimal) + "[solver]\nduration = 1e-3\n", "s.toml");
  EXPECT_EQ(s.source, "s.toml");
  EXPECT_EQ(s.name, "scene");
  const ShapeSpec& staple = s.shapes.at("staple");
  EXPECT_EQ(staple.material, "steel");  // the only material
  EXPECT_EQ(staple.spacing, staple.sphere_diameter);
  EXPECT_EQ(staple.values.number("theta"), 90.0);
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_EQ(s.particles[0].name, "p0");
  EXPECT_EQ(s.particles[1].name, "p1");
  EXPECT_EQ(s.particles[0].position, Vec3::Zero());
  EXPECT_EQ(s.particles[1].position, Vec3(0, 10e-3, 0));
  EXPECT_EQ(s.particles[0].key, "particles[0]");
  EXPECT_EQ(s.places.at("particles[0]").line, 10u);
  EXPECT_EQ(s.places.at("particles[1]").line, 13u);
  EXPECT_EQ(s.table("gravity"), nullptr);
  EXPECT_TRUE(s.entries("walls").empty());
  // The resolved TOML shows every default.
  for (const char* line : {"crown = 0.01227", "spacing = 0.00045", "material = \"steel\"", "name = \"p1\"",
                           "[contact]", "restitution = 0.5", "tangential_ratio = 0.2857142857142857",
                           "[output]", "directory = \"out\"", "density = 7850.0", "rotation = [0.0, 0.0, 0.0]"})
    EXPECT_NE(s.resolved_toml.find(line), std::string::npos) << line << "\n" << s.resolved_toml;
  // Keys of other kinds and sections are not filled in.
  EXPECT_EQ(s.resolved_toml.find("length ="), std::string::npos);
  EXPECT_EQ(s.resolved_toml.find("wire_diameter"), std::string::npos);
  EXPECT_EQ(s.resolved_toml.find("[gravity]"), std::string::npos);
}

TEST(SceneLoader, BoundaryNamesGeneratedAndReadByTheModel) {
  const SceneSpec s = load_scene_text(std::string(kMinimal) + R"(
[[walls]]
point = [0, 0, -0.01]
normal = [0, 0, 2]
[[walls]]
name = "side"
point = [0.05, 0, 0]
normal = [-3, 4, 0]
[[rods]]
x = 0.01
y = 0
[gravity]
acceleration = [0, 0, -9.81]
[solver]
duration = 1e-3
)",
                                      "s.toml");
  const ModelSpec m = model_spec(s);
  ASSERT_EQ(m.walls.size(), 2u);
  EXPECT_EQ(m.walls[0].name, "wall0");
  EXPECT_EQ(m.walls[0].normal, Vec3(0, 0, 2));
  EXPECT_EQ(m.walls[1].name, "side");
  ASSERT_EQ(m.rods.size(), 1u);
  EXPECT_EQ(m.rods[0].name, "rod0");
  EXPECT_EQ(m.rods[0].radius, 0.5e-3);
  ASSERT_TRUE(m.gravity.has_value());
  EXPECT_EQ(*m.gravity, Vec3(0, 0, -9.81));
}

TEST(SceneLoader, GroupsAndShapesOfEveryKind) {
  const SceneSpec s = load_scene_text(R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850
[materials.brass]
young_modulus = 100e9
poisson_ratio = 0.34
density = 8500
[shapes.bar]
kind = "rod"
material = "brass"
length = 5e-3
section = "circle"
wire_diameter = 0.4e-3
[shapes.zed]
kind = "polyline"
material = "steel"
points = [[0, 0, 0], [2e-3, 0, 0], [0, 2e-3, 0], [2e-3, 2e-3, 0]]
spacing = 0.3e-3
yield_stress = 1.2e9
[[particles]]
name = "a"
shape = "bar"
rotation = [0, 0, 90]
[[particles]]
name = "b"
shape = "zed"
position = [0, 0, 5e-3]
[[groups]]
name = "pull"
particles = ["b"]
box_min = [-1, -1, -1]
box_max = [1, 1, 1]
motion = "velocity"
velocity = [0.01, 0, 0]
[[groups]]
name = "hold"
[solver]
duration = 1e-3
)",
                                      "g.toml");
  const ShapeSpec& bar = s.shapes.at("bar");
  EXPECT_EQ(bar.kind, "rod");
  EXPECT_EQ(bar.material, "brass");
  EXPECT_EQ(bar.section.kind, SectionSpec::Kind::Circle);
  EXPECT_EQ(bar.section.diameter, 0.4e-3);
  const ShapeSpec& zed = s.shapes.at("zed");
  EXPECT_EQ(zed.kind, "polyline");
  ASSERT_EQ(zed.values.points("points").size(), 4u);
  EXPECT_EQ(zed.values.points("points")[2], Vec3(0, 2e-3, 0));
  EXPECT_EQ(zed.spacing, 0.3e-3);
  EXPECT_EQ(zed.yield_stress, 1.2e9);
  EXPECT_EQ(s.particles[0].rotation_deg, Vec3(0, 0, 90));
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_EQ(s.groups[0].motion, GroupSpec::Motion::Velocity);
  EXPECT_EQ(s.groups[0].velocity, Vec3(0.01, 0, 0));
  EXPECT_EQ(s.groups[0].particles, std::vector<std::string>{"b"});
  ASSERT_TRUE(s.groups[0].box_min && s.groups[0].box_max);
  EXPECT_EQ(*s.groups[0].box_max, Vec3(1, 1, 1));
  EXPECT_EQ(s.groups[1].motion, GroupSpec::Motion::Clamp);
  EXPECT_TRUE(s.groups[1].particles.empty());
  EXPECT_FALSE(s.groups[1].box_min.has_value());
  EXPECT_EQ(s.places.at("groups[0]").line, 30u);
  expect_same(s, load_scene_text(s.resolved_toml, "resolved.toml"));
}

TEST(SceneLoader, EmbeddedDefaultScene) {
  const SceneSpec s = load_scene_text(default_scene_text(), "<default>");
  EXPECT_EQ(s.source, "<default>");
  EXPECT_EQ(s.particles.size(), 3u);
  const ShapeSpec& staple = s.shapes.at("staple");
  EXPECT_EQ(staple.values.number("crown"), 12.27e-3);
  EXPECT_EQ(staple.values.number("legs"), 5.78e-3);
  EXPECT_EQ(staple.values.number("theta"), 90.0);
  EXPECT_EQ(staple.sphere_diameter, 0.45e-3);
  EXPECT_EQ(staple.spacing, 0.45e-3);
  EXPECT_EQ(s.materials.at("steel").young_modulus, 200e9);
  EXPECT_EQ(s.table("contact")->text("law"), "hertz");
  EXPECT_EQ(s.table("contact")->number("normal_stiffness"), 1e5);
  EXPECT_EQ(s.table("contact")->number("friction"), 0.3);
  // The embedded text is configs/pair_strength.toml.
  EXPECT_EQ(std::string(default_scene_text()), read_file(kRoot / "configs" / "pair_strength.toml"));
}

TEST(SceneLoader, ResolvedTomlReloadsToTheSameScene) {
  std::vector<fs::path> files = toml_files(kRoot / "configs");
  for (const fs::path& p : toml_files(kRoot / "configs" / "examples")) files.push_back(p);
  ASSERT_GE(files.size(), 4u);
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    const SceneSpec a = load_scene_file(p.string());
    const SceneSpec b = load_scene_text(a.resolved_toml, "resolved.toml");
    expect_same(a, b);
    EXPECT_EQ(b.resolved_toml.substr(b.resolved_toml.find('\n')), a.resolved_toml.substr(a.resolved_toml.find('\n')));
  }
  const SceneSpec a = load_scene_text(kMinimal, "s.toml", {"contact.friction=0", "shapes.staple.theta=45", "solver.duration=1"});
  expect_same(a, load_scene_text(a.resolved_toml, "resolved.toml"));
}

// ---------------------------------------------------------------- overrides

TEST(SceneLoader, OverridesApplied) {
  const SceneSpec s = load_scene_text(kMinimal, "s.toml",
                                      {"solver.duration=1", "shapes.staple.theta=60", "contact.friction=0", "contact.law=hooke",
                                       "particles[1].position=[1e-3, 2e-3, 3e-3]", "gravity.acceleration=[0,0,-9.81]",
                                       "scene.name = \"my scene\"", "output.vtk=false", "particles[0].name=first"});
  EXPECT_EQ(s.shapes.at("staple").values.number("theta"), 60.0);
  EXPECT_EQ(s.table("contact")->number("friction"), 0.0);
  EXPECT_EQ(s.table("contact")->text("law"), "hooke");
  EXPECT_EQ(s.particles[1].position, Vec3(1e-3, 2e-3, 3e-3));
  ASSERT_NE(s.table("gravity"), nullptr);
  EXPECT_EQ(s.table("gravity")->vec("acceleration").z(), -9.81);
  EXPECT_EQ(s.name, "my scene");
  EXPECT_FALSE(s.output.vtk);
  EXPECT_EQ(s.particles[0].name, "first");
  EXPECT_EQ(load_scene_text(kMinimal, "s.toml", {"solver.duration=1", "contact.law=\"hooke\""}).table("contact")->text("law"),
            "hooke");
  // A later override wins.
  EXPECT_EQ(load_scene_text(kMinimal, "s.toml", {"solver.duration=1", "contact.friction=0.1", "contact.friction=0.2"})
                .table("contact")
                ->number("friction"),
            0.2);
}

TEST(SceneLoader, BadOverridesNameSetAndKey) {
  EXPECT_EQ(load_error(kMinimal, {"contact.frction=0"}),
            "--set: key 'contact.frction' = 0: unknown key (did you mean 'contact.friction'?)");
  EXPECT_EQ(load_error(kMinimal, {"contact.friction=-1"}), "--set: key 'contact.friction' = -1: must be >= 0 [-]");
  EXPECT_EQ(load_error(kMinimal, {"shapes.staple.theta=200"}),
            "--set: key 'shapes.staple.theta' = 200: must be in (0, 180) [deg]");
  EXPECT_EQ(load_error(kMinimal, {"contact.friction"}).rfind("--set: 'contact.friction' is not KEY=VALUE", 0), 0u);
  EXPECT_EQ(load_error(kMinimal, {"particles[2].shape=staple"}),
            "--set: key 'particles[2].shape' = staple: no such entry: the scene has 2 [[particles]]");
  EXPECT_NE(load_error(kMinimal, {"contacts.friction=0"}).find("unknown section (did you mean 'contact'?)"),
            std::string::npos);
  EXPECT_NE(load_error(kMinimal, {"contact.friction=[1,"}).find("--set: key 'contact.friction' = [1,: not a TOML value"),
            std::string::npos);
  EXPECT_NE(load_error(kMinimal, {"shapes.staple=1"}).find("--set: key 'shapes.staple' = 1: a key of [shapes] is set as"),
            std::string::npos);
  // A new material made by --set is validated like any other.
  EXPECT_NE(load_error(kMinimal, {"materials.alu.young_modulus=70e9"})
                .find("--set: key 'materials.alu.poisson_ratio' = (missing): required key is missing"),
            std::string::npos);
}

// ---------------------------------------------------------------- validation messages

TEST(SceneLoader, MessagesNameFileLineColumnKeyValueAndUnit) {
  const std::string text = std::string(kMinimal) + "\n[contact]\nnormal_stiffness = -1e5\n";
  EXPECT_EQ(load_error(text), "s.toml:18:20: key 'contact.normal_stiffness' = -100000.0: must be > 0 [N/m]");
}

TEST(SceneLoader, EveryProblemIsReported) {
  const std::string text = R"(
[materials.steel]
young_modulus = -1
poisson_ratio = 0.7
density = 7850
[shapes.staple]
kind = "staple"
theta = 0
[[particles]]
shape = "staple"
colour = "red"
)";
  const std::string e = load_error(text);
  EXPECT_NE(e.find("s.toml:3:17: key 'materials.steel.young_modulus' = -1: must be > 0 [Pa]"), std::string::npos) << e;
  EXPECT_NE(e.find("s.toml:4:17: key 'materials.steel.poisson_ratio' = 0.7: must be in (-1, 0.5) [-]"),
            std::string::npos) << e;
  EXPECT_NE(e.find("s.toml:8:9: key 'shapes.staple.theta' = 0: must be in (0, 180) [deg]"), std::string::npos) << e;
  EXPECT_NE(e.find("s.toml:11:10: key 'particles[0].colour' = \"red\": unknown key"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 3) << e;
}

TEST(SceneLoader, RequiredKeysAndStructure) {
  EXPECT_NE(load_error("[scene]\nname = \"x\"\n").find("key 'particles' = (missing): the scene places no [[particles]]"),
            std::string::npos);
  EXPECT_NE(load_error("particles2 = 3\n" + std::string(kMinimal)).find("unknown key (did you mean 'particles'?)"),
            std::string::npos);
  EXPECT_NE(load_error(std::string(kMinimal) + "[contact]\nfriction = nan\n").find("must be finite"), std::string::npos);
  EXPECT_NE(load_error(std::string(kMinimal) + "[[walls]]\nnormal = [0, 1]\npoint = [0, 0, 0]\n")
                .find("key 'walls[0].normal' = [0, 1]: must be a vector [x, y, z] of 3 numbers within +-1e+09 [-]"),
            std::string::npos);
  EXPECT_NE(load_error(std::string(kMinimal) + "[[walls]]\nnormal = [0, 0, 1]\n")
                .find("key 'walls[0].point' = (missing): required key is missing [m]"),
            std::string::npos);
  EXPECT_NE(load_error("[materials.steel]\nyoung_modulus = 1e9\npoisson_ratio = 0.3\ndensity = 1000\n"
                       "[shapes.s]\nkind = \"polyline\"\n[[particles]]\nshape = \"s\"\n")
                .find("s.toml:5:1: key 'shapes.s.points' = (missing): required key is missing (kind = \"polyline\") [m]"),
            std::string::npos);
  EXPECT_NE(load_error("[[particles]]\nshape = \"s\"\n[shapes.s]\nkind = \"rod\"\n")
                .find("key 'shapes.s.material' = (missing): the scene defines no [materials.NAME]"),
            std::string::npos);
}

TEST(SceneLoader, CrossChecks) {
  const std::string base = kMinimal;
  EXPECT_NE(load_error(base + "[[groups]]\nname = \"g\"\nvelocity = [1, 0, 0]\n")
                .find("key 'groups[0].velocity' = [1, 0, 0]: does not apply to motion = \"clamp\" (only to motion = "
                      "\"velocity\")"),
            std::string::npos);
  EXPECT_NE(load_error(base + "[[groups]]\nname = \"g\"\nbox_min = [0, 0, 0]\nbox_max = [1, -1, 1]\n")
                .find("key 'groups[0].box_max' = [1, -1, 1]: every component must be >= box_min"),
            std::string::npos);
  EXPECT_NE(load_error(base + "[[groups]]\nname = \"g\"\n[[groups]]\nname = \"g\"\n")
                .find("key 'groups[1].name' = \"g\": duplicate group name (also groups[0])"),
            std::string::npos);
  EXPECT_NE(load_error(base + "[[rods]]\nx = 0\ny = 0\n[[rods]]\nname = \"rod0\"\nx = 1\ny = 0\n")
                .find("key 'rods[1].name' = \"rod0\": duplicate rod name (also rods[0])"),
            std::string::npos);
  // An integer given for a float keeps its place in messages, from the file or from --set.
  EXPECT_EQ(load_error("spacing = 1\n" + base), "s.toml:1:11: key 'spacing' = 1: unknown key");
  EXPECT_EQ(load_error(base, {"shapes.staple.spacing=1"}),
            "--set: key 'shapes.staple.spacing' = 1: sphere spacing s must not exceed sphere_diameter d = 0.00045 [m]");
  EXPECT_NE(load_error(std::string(base).replace(base.find("kind = \"staple\""), 15, "kind = \"staple\"\nspacing = 1"))
                .find("s.toml:9:11: key 'shapes.staple.spacing' = 1: sphere spacing s must not exceed"),
            std::string::npos);
  // A name that clashes with a generated one.
  EXPECT_EQ(load_error(base + "[[particles]]\nname = \"p0\"\nshape = \"staple\"\n"),
            "s.toml:17:8: key 'particles[2].name' = \"p0\": duplicate particle name (also particles[0])");
  // Defaults follow the kind: a staple turned into a rod gets a rod's keys, not a staple's.
  const SceneSpec rod = load_scene_text(base, "s.toml", {"shapes.staple.kind=rod", "solver.duration=1"});
  EXPECT_EQ(rod.shapes.at("staple").kind, "rod");
  EXPECT_EQ(rod.shapes.at("staple").values.number("length"), 10e-3);
  EXPECT_EQ(rod.resolved_toml.find("theta"), std::string::npos);
}

TEST(SceneLoader, MalformedTomlNamesLineAndColumn) {
  const std::string e = load_error("[scene]\nname = \"x\n");
  EXPECT_EQ(e.rfind("s.toml:2:", 0), 0u) << e;
  EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
}

TEST(SceneLoader, MissingFile) {
  try {
    load_scene_file("does/not/exist.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "does/not/exist.toml: cannot read the scene file");
  }
}

/// Every broken scene is refused (by the loader, the protocol, the builder or the model: the
/// checks of `tangle check`) with a message containing the text of its `# expect:` line.
TEST(SceneLoader, BrokenScenes) {
  const auto files = toml_files(fs::path(kData) / "scenes" / "broken");
  ASSERT_GE(files.size(), 15u);
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    std::istringstream text(read_file(p));
    std::string first, second;
    std::getline(text, first);
    std::getline(text, second);
    ASSERT_EQ(first.rfind("# expect: ", 0), 0u);
    const std::string expect = first.substr(10);
    std::vector<std::string> sets;
    if (second.rfind("# args: ", 0) == 0) {
      std::istringstream args(second.substr(8));
      std::string a;
      while (std::getline(args, a, '|'))
        if (a != "--set") sets.push_back(a);
    }
    try {
      check_job(load_scene_file(p.string(), sets));
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << "message: " << e.what();
    }
  }
}

}  // namespace
}  // namespace tangle
