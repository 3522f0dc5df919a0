// Scene loading: schema, defaults, overrides, validation messages, resolved TOML, key reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "src/core/builder.hpp"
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

void expect_same(const SceneSpec& a, const SceneSpec& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (const auto& [name, m] : a.materials) {
    const MaterialSpec& n = b.materials.at(name);
    EXPECT_EQ(m.name, n.name);
    EXPECT_EQ(m.young_modulus, n.young_modulus);
    EXPECT_EQ(m.poisson_ratio, n.poisson_ratio);
    EXPECT_EQ(m.density, n.density);
  }
  ASSERT_EQ(a.shapes.size(), b.shapes.size());
  for (const auto& [name, s] : a.shapes) {
    const ShapeSpec& t = b.shapes.at(name);
    EXPECT_EQ(s.kind, t.kind) << name;
    EXPECT_EQ(s.crown, t.crown);
    EXPECT_EQ(s.legs, t.legs);
    EXPECT_EQ(s.theta_deg, t.theta_deg);
    EXPECT_EQ(s.length, t.length);
    EXPECT_EQ(s.points, t.points);
    EXPECT_EQ(s.sphere_diameter, t.sphere_diameter);
    EXPECT_EQ(s.spacing, t.spacing);
    EXPECT_EQ(s.section.kind, t.section.kind);
    EXPECT_EQ(s.section.width, t.section.width);
    EXPECT_EQ(s.section.thickness, t.section.thickness);
    EXPECT_EQ(s.section.diameter, t.section.diameter);
    EXPECT_EQ(s.material, t.material);
    EXPECT_EQ(s.yield_stress, t.yield_stress);
  }
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    EXPECT_EQ(a.particles[i].name, b.particles[i].name);
    EXPECT_EQ(a.particles[i].shape, b.particles[i].shape);
    EXPECT_EQ(a.particles[i].position, b.particles[i].position);
    EXPECT_EQ(a.particles[i].rotation_deg, b.particles[i].rotation_deg);
  }
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (std::size_t i = 0; i < a.groups.size(); ++i) {
    EXPECT_EQ(a.groups[i].name, b.groups[i].name);
    EXPECT_EQ(a.groups[i].particles, b.groups[i].particles);
    EXPECT_EQ(a.groups[i].box_min, b.groups[i].box_min);
    EXPECT_EQ(a.groups[i].box_max, b.groups[i].box_max);
    EXPECT_EQ(a.groups[i].motion, b.groups[i].motion);
    EXPECT_EQ(a.groups[i].velocity, b.groups[i].velocity);
  }
  EXPECT_EQ(a.contact.law, b.contact.law);
  EXPECT_EQ(a.contact.normal_stiffness, b.contact.normal_stiffness);
  EXPECT_EQ(a.contact.tangential_ratio, b.contact.tangential_ratio);
  EXPECT_EQ(a.contact.friction, b.contact.friction);
  EXPECT_EQ(a.contact.restitution, b.contact.restitution);
  EXPECT_EQ(a.contact.self_contact, b.contact.self_contact);
  EXPECT_EQ(a.gravity, b.gravity);
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t i = 0; i < a.walls.size(); ++i) {
    EXPECT_EQ(a.walls[i].name, b.walls[i].name);
    EXPECT_EQ(a.walls[i].point, b.walls[i].point);
    EXPECT_LT((a.walls[i].normal - b.walls[i].normal).norm(), 1e-15);
  }
  ASSERT_EQ(a.rods.size(), b.rods.size());
  for (std::size_t i = 0; i < a.rods.size(); ++i) {
    EXPECT_EQ(a.rods[i].name, b.rods[i].name);
    EXPECT_EQ(a.rods[i].x, b.rods[i].x);
    EXPECT_EQ(a.rods[i].y, b.rods[i].y);
    EXPECT_EQ(a.rods[i].radius, b.rods[i].radius);
  }
  EXPECT_EQ(a.output.directory, b.output.directory);
  EXPECT_EQ(a.output.vtk, b.output.vtk);
  EXPECT_EQ(a.output.plots, b.output.plots);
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
  std::set<std::string> seen;
  for (const schema::Key& k : schema::keys()) {
    EXPECT_TRUE(seen.insert(k.pattern()).second) << k.pattern();
    EXPECT_NE(schema::find_section(k.section), nullptr) << k.pattern();
    EXPECT_FALSE(k.doc.empty()) << k.pattern();
    if (k.presence == schema::Presence::Default) {
      SCOPED_TRACE(k.pattern());
      // The default itself passes validation: a scene giving it explicitly is unchanged.
      EXPECT_FALSE(k.default_toml.empty());
    }
    if (!k.when_key.empty()) {
      EXPECT_NE(schema::find_key(k.section, k.when_key), nullptr) << k.pattern();
    }
  }
}

TEST(Schema, DefaultsAgreeWithTheSceneTypes) {
  // A scene that gives nothing optional gets the same values the C++ types default to.
  const SceneSpec s = load_scene_text(kMinimal, "s.toml");
  const ContactSpec c;
  EXPECT_EQ(s.contact.law, c.law);
  EXPECT_EQ(s.contact.normal_stiffness, c.normal_stiffness);
  EXPECT_EQ(s.contact.tangential_ratio, c.tangential_ratio);
  EXPECT_EQ(s.contact.friction, c.friction);
  EXPECT_EQ(s.contact.restitution, c.restitution);
  EXPECT_EQ(s.contact.self_contact, c.self_contact);
  const OutputSpec o;
  EXPECT_EQ(s.output.directory, o.directory);
  EXPECT_EQ(s.output.vtk, o.vtk);
  EXPECT_EQ(s.output.plots, o.plots);
  const ShapeSpec d;
  const ShapeSpec& t = s.shapes.at("staple");
  EXPECT_EQ(t.crown, d.crown);
  EXPECT_EQ(t.legs, d.legs);
  EXPECT_EQ(t.theta_deg, d.theta_deg);
  EXPECT_EQ(t.sphere_diameter, d.sphere_diameter);
  EXPECT_EQ(t.spacing, d.spacing);
  EXPECT_EQ(t.section.kind, d.section.kind);
  EXPECT_EQ(t.section.width, d.section.width);
  EXPECT_EQ(t.section.thickness, d.section.thickness);
  EXPECT_EQ(t.yield_stress, d.yield_stress);
  EXPECT_EQ(SceneSpec().name, s.name);
}

TEST(Schema, KeyReferenceIsUpToDate) {
  const fs::path doc = kRoot / "docs" / "scene-keys.md";
  const std::string generated = schema::key_reference_markdown();
  if (read_file(doc) != generated) {
    std::ofstream("scene-keys.md.generated") << generated;
    FAIL() << doc << " is out of date: regenerate it with `tangle keys > docs/scene-keys.md` "
           << "(the generated text is in scene-keys.md.generated of the test's working directory)";
  }
}

TEST(Schema, KeyReferenceListsEveryKey) {
  const std::string md = schema::key_reference_markdown();
  for (const schema::Key& k : schema::keys()) EXPECT_NE(md.find("`" + k.pattern() + "`"), std::string::npos) << k.pattern();
}

TEST(Schema, ClosestName) {
  EXPECT_EQ(schema::closest("thetta", {"theta", "legs", "crown"}), "theta");
  EXPECT_EQ(schema::closest("young_modulous", {"young_modulus", "density"}), "young_modulus");
  EXPECT_EQ(schema::closest("zzz", {"theta", "legs"}), "");
}

// ---------------------------------------------------------------- defaults and resolution

TEST(SceneLoader, DefaultsFilled) {
  const SceneSpec s = load_scene_text(kMinimal, "s.toml");
  EXPECT_EQ(s.source, "s.toml");
  EXPECT_EQ(s.name, "scene");
  const ShapeSpec& staple = s.shapes.at("staple");
  EXPECT_EQ(staple.material, "steel");  // the only material
  EXPECT_EQ(staple.spacing, staple.sphere_diameter);
  EXPECT_EQ(staple.theta_deg, 90.0);
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_EQ(s.particles[0].name, "p0");
  EXPECT_EQ(s.particles[1].name, "p1");
  EXPECT_EQ(s.particles[0].position, Vec3::Zero());
  EXPECT_EQ(s.particles[1].position, Vec3(0, 10e-3, 0));
  EXPECT_EQ(s.particles[0].source_line, 10u);
  EXPECT_EQ(s.particles[1].source_line, 13u);
  EXPECT_FALSE(s.gravity.has_value());
  EXPECT_TRUE(s.walls.empty());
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

TEST(SceneLoader, WallNormalIsNormalisedAndNamesGenerated) {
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
)",
                                      "s.toml");
  ASSERT_EQ(s.walls.size(), 2u);
  EXPECT_EQ(s.walls[0].name, "wall0");
  EXPECT_EQ(s.walls[0].normal, Vec3(0, 0, 1));
  EXPECT_NEAR((s.walls[1].normal - Vec3(-0.6, 0.8, 0)).norm(), 0, 1e-15);
  ASSERT_EQ(s.rods.size(), 1u);
  EXPECT_EQ(s.rods[0].name, "rod0");
  EXPECT_EQ(s.rods[0].radius, 0.5e-3);
  ASSERT_TRUE(s.gravity.has_value());
  EXPECT_EQ(*s.gravity, Vec3(0, 0, -9.81));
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
)",
                                      "g.toml");
  const ShapeSpec& bar = s.shapes.at("bar");
  EXPECT_EQ(bar.kind, ShapeSpec::Kind::Rod);
  EXPECT_EQ(bar.material, "brass");
  EXPECT_EQ(bar.section.kind, SectionSpec::Kind::Circle);
  EXPECT_EQ(bar.section.diameter, 0.4e-3);
  const ShapeSpec& zed = s.shapes.at("zed");
  EXPECT_EQ(zed.kind, ShapeSpec::Kind::Polyline);
  ASSERT_EQ(zed.points.size(), 4u);
  EXPECT_EQ(zed.points[2], Vec3(0, 2e-3, 0));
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
  EXPECT_EQ(s.groups[0].source_line, 30u);
  expect_same(s, load_scene_text(s.resolved_toml, "resolved.toml"));
}

TEST(SceneLoader, EmbeddedDefaultScene) {
  const SceneSpec s = load_scene_text(default_scene_text(), "<default>");
  EXPECT_EQ(s.source, "<default>");
  EXPECT_EQ(s.particles.size(), 3u);
  const ShapeSpec& staple = s.shapes.at("staple");
  EXPECT_EQ(staple.crown, 12.27e-3);
  EXPECT_EQ(staple.legs, 5.78e-3);
  EXPECT_EQ(staple.theta_deg, 90.0);
  EXPECT_EQ(staple.sphere_diameter, 0.45e-3);
  EXPECT_EQ(staple.spacing, 0.45e-3);
  EXPECT_EQ(s.materials.at("steel").young_modulus, 200e9);
  EXPECT_EQ(s.contact.law, ContactSpec::Law::Hertz);
  EXPECT_EQ(s.contact.normal_stiffness, 1e5);
  EXPECT_EQ(s.contact.friction, 0.3);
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
  const SceneSpec a = load_scene_text(kMinimal, "s.toml", {"contact.friction=0", "shapes.staple.theta=45"});
  expect_same(a, load_scene_text(a.resolved_toml, "resolved.toml"));
}

// ---------------------------------------------------------------- overrides

TEST(SceneLoader, OverridesApplied) {
  const SceneSpec s = load_scene_text(kMinimal, "s.toml",
                                      {"shapes.staple.theta=60", "contact.friction=0", "contact.law=hooke",
                                       "particles[1].position=[1e-3, 2e-3, 3e-3]", "gravity.acceleration=[0,0,-9.81]",
                                       "scene.name = \"my scene\"", "output.vtk=false", "particles[0].name=first"});
  EXPECT_EQ(s.shapes.at("staple").theta_deg, 60.0);
  EXPECT_EQ(s.contact.friction, 0.0);
  EXPECT_EQ(s.contact.law, ContactSpec::Law::Hooke);
  EXPECT_EQ(s.particles[1].position, Vec3(1e-3, 2e-3, 3e-3));
  ASSERT_TRUE(s.gravity.has_value());
  EXPECT_EQ(s.gravity->z(), -9.81);
  EXPECT_EQ(s.name, "my scene");
  EXPECT_FALSE(s.output.vtk);
  EXPECT_EQ(s.particles[0].name, "first");
  EXPECT_EQ(load_scene_text(kMinimal, "s.toml", {"contact.law=\"hooke\""}).contact.law, ContactSpec::Law::Hooke);
  // A later override wins.
  EXPECT_EQ(load_scene_text(kMinimal, "s.toml", {"contact.friction=0.1", "contact.friction=0.2"}).contact.friction, 0.2);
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
                .find("key 'walls[0].normal' = [0, 1]: must be a vector [x, y, z] of 3 finite numbers [-]"),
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
  const SceneSpec rod = load_scene_text(base, "s.toml", {"shapes.staple.kind=rod"});
  EXPECT_EQ(rod.shapes.at("staple").kind, ShapeSpec::Kind::Rod);
  EXPECT_EQ(rod.shapes.at("staple").length, 10e-3);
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

/// Every broken scene is refused (by the loader, or by the builder for what only building
/// shows) with a message containing the text of its `# expect:` line.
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
      build_scene(load_scene_file(p.string(), sets));
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << "message: " << e.what();
    }
  }
}

}  // namespace
}  // namespace tangle
