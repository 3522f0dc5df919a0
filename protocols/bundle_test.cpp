// The bundle tensile test as a protocol (docs/design.md §4.3): its keys, and the placement of
// the poured staples, the box's floor and side walls, the two claws and the gravity that the
// weight ratio sets. The stages are run by bundle_stages.cpp.
#include "protocols/bundle_test.hpp"

#include <cmath>

#include "protocols/protocol.hpp"
#include "protocols/run_setup.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

constexpr const char* kSection = "bundle_test";

/// A [[walls]] entry of the box.
ValueTable wall_entry(std::size_t index, const std::string& name, const Vec3& point, const Vec3& normal) {
  ValueTable w("walls[" + std::to_string(index) + "].", 0);
  w.set("name", name);
  w.set("point", point);
  w.set("normal", normal);
  return w;
}

/// A [[rods]] entry of a claw.
ValueTable rod_entry(std::size_t index, const std::string& name, double x, double y, double radius, double bottom) {
  ValueTable r("rods[" + std::to_string(index) + "].", 0);
  r.set("name", name);
  r.set("x", x);
  r.set("y", y);
  r.set("radius", radius);
  r.set("bottom", bottom);
  return r;
}

class BundleTest : public Protocol {
 public:
  std::string section() const override { return kSection; }

  void add_keys(schema::Schema& s) const override {
    using namespace schema;
    s.add({kSection, Layout::Table, false,
           "The bundle tensile test: staples of one shape poured into a box and settled under gravity, two claws of "
           "vertical rods lowered into the pile, the side walls removed, the claws pulled apart along x to failure. "
           "It places its own particles, walls, rods and gravity: a scene with [bundle_test] has none of its own."});
    auto f = [](const char* name, const char* def, const char* unit, const char* doc) {
      return flt(kSection, name, def, unit, doc);
    };
    s.add({of_type(Type::String, kSection, "shape", "", "", "Name of the staples' shape."),
           bounded(of_type(Type::Int, kSection, "count", "2000", "", "Number of staples poured."), closed(1)),
           bounded(of_type(Type::Int, kSection, "seed", "1", "", "Seed of the random positions and orientations."),
                   closed(0)),
           bounded(of_type(Type::Vec3, kSection, "box", "[100e-3, 42e-3, 35e-3]", "m",
                           "Inner size of the box (x, y, height): floor at z = 0, centred on x = y = 0."),
                   open(0)),
           enm(kSection, "fill", {"box", "rain"}, "\"box\"",
               "Where the staples are inserted before they settle: in the box itself (random sequential insertion "
               "fills the pile's volume) or in a column above it, from which they rain into it."),
           bounded(f("rain_height", "1.0", "-", "Height of the rain column over the box height (fill = \"rain\")."),
                   open(0)),
           bounded(f("gap", "0.05", "-", "Least gap between inserted staples, as a fraction of the sphere diameter."),
                   closed(0), closed(10)),
           bounded(f("weight_ratio", "1e8", "-",
                     "E l^2 / (m g) with m a staple's (scaled) mass: sets g, so the weight E l^2 / ratio of a staple "
                     "is the same at any mass scaling."),
                   open(0)),
           bounded(f("pour_damping", "0.3", "-", "Cundall local damping while pouring and settling."), closed(0),
                   open(1)),
           bounded(f("settle_energy", "1e-3", "-",
                     "Settled when the mean kinetic energy per staple is below this times W d (W the weight of a "
                     "staple, d the sphere diameter) ..."),
                   open(0)),
           bounded(f("settle_force", "0.1", "-", "... and the largest net force on a staple below this times W."),
                   open(0)),
           bounded(f("settle_time", "40", "-",
                     "Longest settling stage, in free-fall times sqrt(2 H / g) of the box height H; a stage that "
                     "does not settle by then is reported as unsettled and the run goes on."),
                   open(0)),
           bounded(of_type(Type::Int, kSection, "claw_rods", "6", "", "Vertical rods per claw, evenly across y."),
                   closed(1)),
           bounded(f("claw_radius", "0.6e-3", "m", "Radius of a claw's rods (nail-sized)."), open(0),
                   closed(kLargestParticleSize)),
           bounded(f("claw_separation", "65e-3", "m", "Distance L0 between the two claws' rows of rods."), open(0)),
           enm(kSection, "claw_insertion", {"grown", "lowered"}, "\"grown\"",
               "How the claws enter the settled pile: grown in place, each rod standing at its place from the "
               "clearance above the floor up and its radius growing from nothing, so that it pushes the staples "
               "aside and never down; or lowered from above the pile, tips first."),
           bounded(f("claw_speed", "0.2", "m/s",
                     "Speed at which the claws enter the pile: of a rod's surface as it grows, or of its tip as it "
                     "is lowered."),
                   open(0)),
           bounded(f("claw_clearance", "1e-3", "m", "Height of the claws' tips above the floor once they are in the pile."),
                   closed(0)),
           bounded(f("claw_stop_overlap", "0.2", "-",
                     "A rod being lowered stops where it presses a sphere by more than this fraction of the sphere "
                     "diameter, a growing rod pauses while it does: it has met a staple it cannot push aside (one "
                     "held against the floor under its tip, or by the staples around it), which it would otherwise "
                     "crush."),
                   open(0), open(1)),
           bounded(f("pull_speed", "0.2", "m/s", "Rate at which the claw separation grows (each claw at half of it)."),
                   open(0)),
           bounded(f("pull_damping", "0.0", "-", "Cundall local damping while pulling."), closed(0), open(1)),
           bounded(f("ramp_strain", "0.01", "-", "The pull speed is reached smoothly over this strain u / L0."),
                   closed(0)),
           bounded(f("sample_strain", "0.002", "-", "Strain u / L0 between rows of the force series."), open(0)),
           bounded(f("max_strain", "5.0", "-", "Largest strain u / L0; the pull stops there at the latest."), open(0)),
           bounded(f("failure_fraction", "0.05", "-",
                     "Failed when the force stays below this fraction of the peak, or no chain of contacts joins "
                     "the claws, ..."),
                   open(0), open(1)),
           bounded(f("failure_strain", "0.25", "-", "... over this strain u / L0."), open(0)),
           bounded(f("snapshot_strain", "0.5", "-", "Strain between VTK snapshots of the pull."), open(0)),
           enm(kSection, "until", {"pulled", "clawed"}, "\"pulled\"",
               "How far the run goes: through the pull (\"pulled\"), or to the clawed pile, whose clawed.state a "
               "later run pulls (--from)."),
           bounded(f("checkpoint_interval", "600", "s",
                     "Wall time between checkpoints (besides the end of each stage and a stop by a signal)."),
                   open(0))});
  }

  void place(SceneSpec& scene) const override {
    const BundleSpec b(*scene.table(kSection));
    SceneProblems problems;
    for (const char* own : {"particles", "walls", "rods", "gravity"})
      if (!scene.entries(own).empty())
        problems.add(scene, own, std::string("[bundle_test] places its own ") + own + ": remove them from the scene");
    if (!scene.groups.empty()) problems.add(scene, "groups", "[bundle_test] holds its claws, not groups: remove [[groups]]");
    const auto shape = scene.shapes.find(b.shape);
    if (shape == scene.shapes.end()) {
      std::vector<std::string> names;
      for (const auto& [name, s] : scene.shapes) names.push_back(name);
      problems.add(scene, "bundle_test.shape", unknown_name_text("shape", b.shape, names));
    }
    if (0.5 * b.claw_separation + b.claw_radius >= 0.5 * b.box.x())
      problems.add(scene, "bundle_test.claw_separation",
                   "the claws must stand inside the pile: the box is " + number_text(b.box.x()) + " m long in x",
                   "m");
    if (b.claw_rods * 2 * b.claw_radius >= b.box.y())
      problems.add(scene, "bundle_test.claw_rods", "the claw's rods do not fit across the box's width");
    problems.throw_if_any();
    place_staples(scene, b, shape->second);
    place_box_and_claws(scene, b, shape->second.sphere_diameter);
    const double weight = staple_weight(scene, b);
    ValueTable gravity("gravity.", 0);
    gravity.set("acceleration", Vec3(0, 0, -weight / staple_mass(scene, shape->second)));
    scene.sections["gravity"] = {gravity};
  }

  RunExtent extent(const SceneSpec& scene) const override {
    const BundleSpec b(*scene.table(kSection));
    const double g = -scene.table("gravity")->vec("acceleration").z();
    const double settling = 2 * b.settle_time * std::sqrt(2 * b.box.z() / g);
    const double lowering = (b.rain ? 1 + b.rain_height : 1) * b.box.z() / b.claw_speed;
    const double insertion = b.claws_grown ? b.claw_growth_limit() : lowering;
    const double pull = b.pull_time();
    return {settling + insertion + pull, b.max_strain,
            "bundle_test.settle_time and weight_ratio (the free-fall time), bundle_test.claw_speed, "
            "bundle_test.max_strain, ramp_strain and pull_speed"};
  }

  /// The growth u of the claws' separation; increments are strains u / L0.
  std::optional<LoadParameter> load(const SceneSpec& scene) const override {
    const BundleSpec b(*scene.table(kSection));
    return LoadParameter{b.pull_speed, b.claw_separation, b.pull_ramp_time()};
  }

  /// Each claw moves by half the growth of the separation, A towards -x and B towards +x.
  std::vector<std::pair<std::string, Vec3>> driven_boundaries(const SceneSpec& scene) const override {
    const BundleSpec b(*scene.table(kSection));
    std::vector<std::pair<std::string, Vec3>> claws;
    for (const char* claw : {"A", "B"})
      for (int k = 0; k < b.claw_rods; ++k)
        claws.emplace_back(std::string("claw_") + claw + "_" + std::to_string(k + 1),
                           Vec3(claw[0] == 'A' ? -0.5 : 0.5, 0, 0));
    return claws;
  }

  int run(RunSetup& run) const override {
    const BundleSpec b(*run.scene.table(kSection));
    return run.quasistatic ? run_bundle_pull_quasistatic(run, b) : run_bundle_stages(run, b);
  }

  std::vector<std::pair<std::string, std::string>> sweep_aliases(const SceneSpec& scene) const override {
    const BundleSpec b(*scene.table(kSection));
    return {{"theta", "shapes." + b.shape + ".theta"},
            {"seed", "bundle_test.seed"},
            {"rate", "bundle_test.pull_speed"},
            {"count", "bundle_test.count"}};
  }

  SweepSummary sweep_summary() const override {
    return {"bundle_summary.csv",
            {"strength_N", "strength_over_El2", "strain_at_peak", "failed", "strain_at_failure", "packing_fraction",
             "max_overlap_over_d", "wall_time_s"},
            "strength_over_El2",
            "F_max / (E l^2)"};
  }

  bool starts_from_states() const override { return true; }

  std::string states_table() const override { return kBundleStatesTable; }

 private:
  /// The staples, inserted at random without overlap (src/build/insertion.hpp).
  static void place_staples(SceneSpec& scene, const BundleSpec& b, const ShapeSpec& shape) {
    InsertionOptions o;
    o.region = b.insertion_region();
    o.count = b.count;
    o.seed = b.seed;
    o.gap = b.gap * shape.sphere_diameter;
    o.wall_gap = o.gap;
    std::vector<PlacementSpec> placed;
    try {
      placed = insert_particles(shape, o);
    } catch (const InputError& e) {
      throw scene.error("bundle_test.count", e.what());
    }
    for (PlacementSpec& p : placed) {
      p.key = kSection;
      scene.particles.push_back(std::move(p));
    }
  }

  /// Floor and side walls of the box; the claws' rods above everything inserted.
  static void place_box_and_claws(SceneSpec& scene, const BundleSpec& b, double d) {
    const double hx = 0.5 * b.box.x(), hy = 0.5 * b.box.y();
    std::vector<ValueTable>& walls = scene.sections["walls"];
    walls.push_back(wall_entry(walls.size(), "floor", Vec3::Zero(), Vec3::UnitZ()));
    walls.push_back(wall_entry(walls.size(), "side_x_min", Vec3(-hx, 0, 0), Vec3::UnitX()));
    walls.push_back(wall_entry(walls.size(), "side_x_max", Vec3(hx, 0, 0), -Vec3::UnitX()));
    walls.push_back(wall_entry(walls.size(), "side_y_min", Vec3(0, -hy, 0), Vec3::UnitY()));
    walls.push_back(wall_entry(walls.size(), "side_y_max", Vec3(0, hy, 0), -Vec3::UnitY()));
    std::vector<ValueTable>& rods = scene.sections["rods"];
    const double bottom = b.claw_start_height(d);
    for (const char* claw : {"A", "B"}) {
      const double x = (claw[0] == 'A' ? -0.5 : 0.5) * b.claw_separation;
      for (int k = 0; k < b.claw_rods; ++k) {
        const double y = -hy + (k + 0.5) * b.box.y() / b.claw_rods;
        rods.push_back(rod_entry(rods.size(), std::string("claw_") + claw + "_" + std::to_string(k + 1), x, y,
                                 b.claw_radius, bottom));
      }
    }
  }

  /// A staple's mass as the run scales it [kg].
  static double staple_mass(const SceneSpec& scene, const ShapeSpec& shape) {
    const std::vector<Vec3> p = backbone_polyline(shape);
    double length = 0;
    for (std::size_t k = 0; k + 1 < p.size(); ++k) length += (p[k + 1] - p[k]).norm();
    return scene.materials.at(shape.material).density * shape.section.area() * length *
           scene.table("solver")->number("mass_scale");
  }
};

}  // namespace

BundleSpec::BundleSpec(const ValueTable& t)
    : shape(t.text("shape")),
      count(static_cast<int>(t.integer("count"))),
      seed(static_cast<std::uint64_t>(t.integer("seed"))),
      box(t.vec("box")),
      rain(t.text("fill") == "rain"),
      rain_height(t.number("rain_height")),
      gap(t.number("gap")),
      weight_ratio(t.number("weight_ratio")),
      pour_damping(t.number("pour_damping")),
      settle_energy(t.number("settle_energy")),
      settle_force(t.number("settle_force")),
      settle_time(t.number("settle_time")),
      claw_rods(static_cast<int>(t.integer("claw_rods"))),
      claw_radius(t.number("claw_radius")),
      claw_separation(t.number("claw_separation")),
      claws_grown(t.text("claw_insertion") == "grown"),
      claw_speed(t.number("claw_speed")),
      claw_clearance(t.number("claw_clearance")),
      claw_stop_overlap(t.number("claw_stop_overlap")),
      pull_speed(t.number("pull_speed")),
      pull_damping(t.number("pull_damping")),
      ramp_strain(t.number("ramp_strain")),
      sample_strain(t.number("sample_strain")),
      max_strain(t.number("max_strain")),
      failure_fraction(t.number("failure_fraction")),
      failure_strain(t.number("failure_strain")),
      snapshot_strain(t.number("snapshot_strain")),
      checkpoint_interval(t.number("checkpoint_interval")),
      until_clawed(t.text("until") == "clawed") {}

Box BundleSpec::insertion_region() const {
  const Vec3 half(0.5 * box.x(), 0.5 * box.y(), 0);
  if (!rain) return {-half, half + Vec3(0, 0, box.z())};
  return {-half + Vec3(0, 0, box.z()), half + Vec3(0, 0, box.z() * (1 + rain_height))};
}

double BundleSpec::claw_start_height(double d) const { return insertion_region().max.z() + claw_radius + d; }

double staple_weight(const SceneSpec& scene, const BundleSpec& b) {
  const ShapeSpec& shape = scene.shapes.at(b.shape);
  const double l = find_shape_kind(shape.kind)->reference_length(shape.values);
  return scene.materials.at(shape.material).young_modulus * l * l / b.weight_ratio;
}

bool FailureWatch::add(double strain, double force, bool connected) {
  if (force > peak) {
    peak = force;
    strain_at_peak = strain;
  }
  const bool holds = connected && force >= fraction * peak;
  if (holds || peak <= 0) below_since = -1;
  else if (below_since < 0) below_since = strain;
  if (failure == BundleFailure::None && below_since >= 0 && strain - below_since >= window) {
    failure = connected ? BundleFailure::ForceLost : BundleFailure::PathLost;
    strain_at_failure = below_since;
  }
  return failure != BundleFailure::None;
}

const Protocol& bundle_test_protocol() {
  static const BundleTest p;
  return p;
}

}  // namespace tangle
