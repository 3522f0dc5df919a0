#include "protocols/bundle_pile.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/run_setup.hpp"
#include "src/analysis/load_path.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/plot.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {

const char* stage_name(BundleStage s) {
  static const char* names[] = {"pour", "claws", "pull", "done"};
  return names[static_cast<int>(s)];
}

BundleProgress read_clawed_pile_state(const std::string& path, System& system, Model& model, const std::string& reader) {
  StateReader in(path);
  read_spheres(in, system);
  model.read_state(in);
  BundleProgress progress;
  progress.read(in);
  in.finish();
  if (progress.stage != BundleStage::Claws)
    throw InputError("state file " + path + ": " + reader + " pulls a clawed pile (clawed.state), not one written " +
                     "after the " + stage_name(progress.stage) + " stage");
  return progress;
}

const std::vector<std::string>& bundle_force_columns() {
  static const std::vector<std::string> columns = {
      "strain",           "separation_m",    "force_N",            "force_over_El2", "claw_A_N", "claw_B_N",
      "floor_friction_N", "claws_connected", "max_overlap_over_d", "contacts"};
  return columns;
}

void BundleProgress::write(StateWriter& out) const {
  out.section("bundle progress");
  out.put(static_cast<std::int64_t>(stage));
  for (double v : {stage_start, claws_stop, next_sample, next_snapshot, watch.peak, watch.strain_at_peak,
                   floor_friction_at_peak, watch.below_since, watch.strain_at_failure, settle_end[0], settle_end[1],
                   wall[0], wall[1], wall[2], max_overlap, packing_fraction, pile_height})
    out.put(v);
  for (std::int64_t v : {std::int64_t(inserting), static_cast<std::int64_t>(watch.failure),
                         static_cast<std::int64_t>(settled[0]), static_cast<std::int64_t>(settled[1]), force_rows,
                         stage_rows, state_rows})
    out.put(v);
  out.put(static_cast<std::int64_t>(snapshots.size()));
  for (const VtkSeries::Entry& e : snapshots) {
    out.put(e.time);
    out.put(e.spheres);
    out.put(e.boundaries);
  }
}

void BundleProgress::read(StateReader& in) {
  in.section("bundle progress");
  const std::int64_t s = in.get_int();
  if (s < 0 || s > 3) throw InputError("state file " + in.path() + ": damaged stage");
  stage = static_cast<BundleStage>(s);
  for (double* v : {&stage_start, &claws_stop, &next_sample, &next_snapshot, &watch.peak, &watch.strain_at_peak,
                    &floor_friction_at_peak, &watch.below_since, &watch.strain_at_failure, &settle_end[0],
                    &settle_end[1], &wall[0], &wall[1], &wall[2], &max_overlap, &packing_fraction, &pile_height})
    *v = in.get_double();
  inserting = in.get_int() != 0;
  const std::int64_t failure = in.get_int();
  if (failure < 0 || failure > 2) throw InputError("state file " + in.path() + ": damaged failure state");
  watch.failure = static_cast<BundleFailure>(failure);
  settled[0] = static_cast<Settled>(in.get_int());
  settled[1] = static_cast<Settled>(in.get_int());
  force_rows = in.get_int();
  stage_rows = in.get_int();
  state_rows = in.get_int();
  snapshots.resize(static_cast<std::size_t>(std::max<std::int64_t>(0, in.get_int())));
  for (VtkSeries::Entry& e : snapshots) {
    e.time = in.get_double();
    e.spheres = in.get_string();
    e.boundaries = in.get_string();
  }
}

void BundleProgress::restart_outputs() {
  force_rows = stage_rows = state_rows = 0;
  snapshots.clear();
  wall[0] = wall[1] = wall[2] = 0;
}

BundleBoundaries::BundleBoundaries(const BoundaryTerm& term) {
  const auto& boundaries = term.boundaries();
  for (std::size_t k = 0; k < boundaries.size(); ++k) {
    const std::string& name = boundaries[k]->name();
    if (name == "floor") floor = k;
    else if (name.rfind("side_", 0) == 0) side_walls.push_back(k);
    else if (name.rfind("claw_A_", 0) == 0) claw_a.push_back(k);
    else if (name.rfind("claw_B_", 0) == 0) claw_b.push_back(k);
  }
}

/// The sum of the tangential forces of the floor's contacts, k_t |xi| (capped by mu F_n) [N].
double BundleBoundaries::floor_friction(const BoundaryTerm& term, double k_t) const {
  double total = 0;
  for (std::size_t c = 0; c < term.candidate_count(); ++c)
    if (term.candidate_boundary(c) == floor && term.history(c).fn > 0) total += k_t * term.history(c).xi.norm();
  return total;
}

/// Whether a chain of touching staples joins a staple touching claw A to one touching claw B.
bool BundleBoundaries::claws_connected(const System& system, const Model& model) const {
  const std::size_t n = system.particles.size();
  std::vector<char> touches_a(n, 0), touches_b(n, 0);
  const BoundaryTerm& term = *model.boundary_contacts();
  auto in = [](const std::vector<std::size_t>& set, std::size_t k) { return std::find(set.begin(), set.end(), k) != set.end(); };
  for (std::size_t c = 0; c < term.candidate_count(); ++c) {
    if (!(term.history(c).fn > 0)) continue;
    const int particle = system.spheres.particle[term.candidate_sphere(c)];
    if (in(claw_a, term.candidate_boundary(c))) touches_a[particle] = 1;
    if (in(claw_b, term.candidate_boundary(c))) touches_b[particle] = 1;
  }
  std::vector<std::pair<int, int>> touching;
  if (const SphereContactTerm* contacts = model.sphere_contacts()) {
    const PairList& pairs = contacts->pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = system.spheres.particle[pairs[k].first], b = system.spheres.particle[pairs[k].second];
      if (a != b && contacts->history().fn[k] > 0) touching.emplace_back(a, b);
    }
  }
  return analysis::joined(n, touches_a, touches_b, touching);
}

std::vector<std::size_t> BundleBoundaries::claw_rods() const {
  std::vector<std::size_t> rods = claw_a;
  rods.insert(rods.end(), claw_b.begin(), claw_b.end());
  return rods;
}

/// The walls and claws as plain geometry, framed around the pile and the claws.
VtkBoundaries BundleBoundaries::geometry(const BoundaryTerm& term, const BundleSpec& b, double l, double d) const {
  VtkBoundaries out;
  double hx = 0.5 * b.box.x();
  for (std::size_t k : claw_rods()) hx = std::max(hx, std::abs(term.boundaries()[k]->position().x()) + l);
  const double top = b.claw_start_height(d) + l;
  const VtkBox frame{Vec3(-hx, -0.5 * b.box.y() - l, 0), Vec3(hx, 0.5 * b.box.y() + l, top)};
  for (const auto& boundary : term.boundaries()) {
    if (!boundary->active) continue;
    if (const auto* wall = dynamic_cast<const Wall*>(boundary.get())) {
      VtkPolygon face = clip_plane_to_box(wall->point(), wall->normal(), frame);
      if (!face.corners.empty()) out.walls.push_back(std::move(face));
    } else if (const auto* rod = dynamic_cast<const Rod*>(boundary.get())) {
      const Vec3 axis = rod->axis();
      const double bottom = std::isfinite(rod->bottom()) ? rod->bottom() : 0.0;
      out.rods.push_back({Vec3(axis.x(), axis.y(), bottom), Vec3(axis.x(), axis.y(), top), rod->radius()});
    }
  }
  return out;
}

BundleScales::BundleScales(const SceneSpec& scene, const BundleSpec& b) {
  const ShapeSpec& shape = scene.shapes.at(b.shape);
  l = find_shape_kind(shape.kind)->reference_length(shape.values);
  weight = staple_weight(scene, b);
  force_unit = weight * b.weight_ratio;  // E l^2
  d = shape.sphere_diameter;
  const ValueTable& contact = *scene.table("contact");
  k_t = contact.number("tangential_ratio") * contact.number("normal_stiffness");
}

BundleOutputs::BundleOutputs(RunSetup& r, const BundleSpec& spec, const BundleBoundaries& boundaries,
                             const BundleScales& s)
    : run(r), b(spec), roles(boundaries), scales(s), vtk(r.out_dir, "bundle") {}

void BundleOutputs::snapshot(BundleProgress& p, double time, const std::vector<Vec3>& forces,
                             const std::string& picture, const std::string& title) {
  if (!run.scene.output.vtk) return;
  const VtkSnapshotFiles files =
      vtk.add(time, run.built.system, forces, roles.geometry(*run.model->boundary_contacts(), b, scales.l, scales.d));
  p.snapshots = vtk.entries();
  if (picture.empty() || !run.scene.output.plots) return;
  const std::string problem = render_snapshot({files.spheres, files.boundaries, run.path(picture), title});
  if (problem.empty()) run.log.info("picture: " + run.path(picture));
  else run.log.warn("picture " + picture + " not drawn: " + problem);
}

void BundleOutputs::write_pile_state(BundleProgress& p, CsvTable& states, const std::string& file, double strain,
                                     double time) {
  StateWriter out;
  write_spheres(out, run.built.system);
  run.model->write_state(out);
  p.write(out);
  out.write(run.path(file));
  states.add_text_row({stage_name(p.stage), format_number(strain), format_number(time), file});
  p.state_rows = static_cast<std::int64_t>(states.rows());
}

void BundleOutputs::write_result(const BundleProgress& p,
                                 const std::vector<std::pair<std::string, double>>& path_columns,
                                 const std::string& path) {
  std::vector<std::pair<std::string, double>> summary = bundle_result(run.scene, b, p, scales.weight);
  summary.insert(summary.end(), path_columns.begin(), path_columns.end());
  summary.insert(summary.end(), {{"wall_pour_s", p.wall[0]},
                                 {"wall_claws_s", p.wall[1]},
                                 {"wall_pull_s", p.wall[2]},
                                 {"wall_time_s", p.wall[0] + p.wall[1] + p.wall[2]}});
  std::vector<std::string> columns;
  std::vector<double> values;
  for (const auto& [c, v] : summary) {
    columns.push_back(c);
    values.push_back(v);
  }
  CsvTable table(run.path("bundle_summary.csv"), columns);
  table.add_row(values);
  table.flush();
  run.plot("bundle_force.csv", "bundle_force.png", "strain", "force_N",
           format("Bundle of %d staples, theta = %g deg%s", b.count, summary[0].second, path.c_str()),
           "strain u / L0", "F [N]");
  run.log.info(bundle_result_text(p, scales.force_unit));
}

std::vector<std::pair<std::string, double>> bundle_result(const SceneSpec& scene, const BundleSpec& b,
                                                          const BundleProgress& p, double weight) {
  const ShapeSpec& shape = scene.shapes.at(b.shape);
  const FailureWatch& w = p.watch;
  const bool failed = w.failure != BundleFailure::None;
  return {{"theta_deg", shape.values.has("theta") ? shape.values.number("theta") : 0.0},
          {"mu", scene.table("contact")->number("friction")},
          {"count", double(b.count)},
          {"seed", double(b.seed)},
          {"packing_fraction", p.packing_fraction},
          {"pile_height_m", p.pile_height},
          {"weight_N", weight},
          {"pour_settled", double(p.settled[0] == Settled::Yes)},
          {"claws_settled", double(p.settled[1] == Settled::Yes)},
          {"strength_N", w.peak},
          {"strength_over_El2", w.peak / (weight * b.weight_ratio)},
          {"strain_at_peak", w.strain_at_peak},
          {"failed", double(failed)},
          {"failure", double(static_cast<int>(w.failure))},
          {"strain_at_failure", failed ? w.strain_at_failure : b.max_strain},
          {"floor_friction_at_peak_N", p.floor_friction_at_peak},
          {"max_overlap_over_d", p.max_overlap}};
}

std::string bundle_result_text(const BundleProgress& p, double force_unit) {
  const FailureWatch& w = p.watch;
  const bool failed = w.failure != BundleFailure::None;
  const char* why[] = {"not failed by the largest strain", "the force stayed below the failure fraction of the peak",
                       "no chain of contacts joined the claws"};
  return format("bundle strength %.5g N (F/(E l^2) = %.4e) at strain %.4g; %s%s; floor friction at the peak %.4g N; "
                "largest overlap %.3g d",
                w.peak, w.peak / force_unit, w.strain_at_peak, why[static_cast<int>(w.failure)],
                failed ? format(" from strain %.4g", w.strain_at_failure).c_str() : "", p.floor_friction_at_peak,
                p.max_overlap);
}

}  // namespace tangle
