#include "protocols/state_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "models/bond.hpp"
#include "protocols/protocol.hpp"
#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"
#include "src/io/state_file.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

/// Share of the total tensile force the chain staples carry, and the load-bearing threshold
/// relative to the mean normal force (docs/design.md §9).
constexpr double kChainForceShare = 1.0 / 3, kBearingFraction = 1e-3;

/// The run's own scene, as it resolved it; InputError when the folder holds no run.
SceneSpec scene_of_run(const std::string& directory) {
  const std::string file = directory + "/scene.resolved.toml";
  if (!fs::is_directory(directory)) throw InputError("run folder " + directory + ": no such folder");
  if (!fs::exists(file)) throw InputError("run folder " + directory + ": holds no run (no scene.resolved.toml)");
  return load_scene_file(file);
}

/// The table's column `name`; InputError naming the table when it has none.
int required_column(const CsvRows& table, const std::string& name, const std::string& path) {
  const int c = table.column(name);
  if (c < 0) throw InputError("states table " + path + ": no column '" + name + "'");
  return c;
}

/// The states a run's table lists, their files in the run's folder.
std::vector<SavedState> read_states_table(const std::string& directory, const std::string& table) {
  const std::string path = directory + "/" + table;
  if (!fs::exists(path)) throw InputError("run folder " + directory + ": holds no states (no " + table + ")");
  const CsvRows rows = read_csv(path);
  const int stage = required_column(rows, "stage", path), file = required_column(rows, "file", path);
  required_column(rows, "strain", path);
  required_column(rows, "time_s", path);
  std::vector<SavedState> states;
  for (std::size_t r = 0; r < rows.rows.size(); ++r) {
    const std::vector<std::string>& row = rows.rows[r];
    SavedState s{row.at(stage), fs::path(row.at(file)).stem().string(), directory + "/" + row.at(file),
                 rows.number(r, "strain"), rows.number(r, "time_s")};
    if (!std::isfinite(s.strain) || !std::isfinite(s.time))
      throw InputError("states table " + path + ": row " + std::to_string(r + 1) + " has no strain or time");
    states.push_back(std::move(s));
  }
  if (states.empty()) throw InputError("run folder " + directory + ": holds no states (" + table + " lists none)");
  return states;
}

/// The protocol's states table, or InputError when it saves no states.
std::string states_table_of(const SceneSpec& scene, const std::string& directory) {
  const Protocol& protocol = protocol_of(scene);
  const std::string table = protocol.states_table();
  if (table.empty())
    throw InputError("run folder " + directory + ": the " +
                     (protocol.section().empty() ? std::string("run without a protocol")
                                                 : "[" + protocol.section() + "] protocol") +
                     " saves no states to analyse");
  return table;
}

/// The least and the largest strain of the states.
std::pair<double, double> strain_range(const std::vector<SavedState>& states) {
  TANGLE_CHECK(!states.empty(), "no states to choose from");
  const auto [lowest, highest] = std::minmax_element(states.begin(), states.end(), [](const auto& a, const auto& b) {
    return a.strain < b.strain;
  });
  return {lowest->strain, highest->strain};
}

}  // namespace

SavedRun::SavedRun(const std::string& directory)
    : directory_(directory),
      scene_(scene_of_run(directory)),
      table_(states_table_of(scene_, directory)),
      states_(read_states_table(directory, table_)) {
  built_ = build_run_system(scene_);
  model_ = assemble_run_model(scene_, built_.system);
}

void read_saved_state(const std::string& path, System& system, Model& model) {
  StateReader in(path);
  read_spheres(in, system);
  model.read_state(in);
}

double SavedRun::pinball_radius() const {
  double l = 0;
  for (const Particle& p : built_.system.particles) {
    const ShapeSpec& shape = scene_.shapes.at(p.shape);
    l = std::max(l, find_shape_kind(shape.kind)->reference_length(shape.values));
  }
  return 2 * l;
}

bool within_states(const std::vector<SavedState>& states, double strain) {
  const auto [lowest, highest] = strain_range(states);
  return strain >= lowest && strain <= highest;
}

std::vector<std::size_t> states_at(const std::vector<SavedState>& states, const std::vector<double>& strains) {
  std::vector<std::size_t> chosen;
  for (double strain : strains) {
    if (!within_states(states, strain)) {
      const auto [lowest, highest] = strain_range(states);
      throw InputError("--at " + number_text(strain) + ": outside the run, whose states span strains " +
                       number_text(lowest) + " to " + number_text(highest));
    }
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < states.size(); ++k)
      if (std::abs(states[k].strain - strain) <= std::abs(states[nearest].strain - strain)) nearest = k;
    chosen.push_back(nearest);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return chosen;
}

std::vector<analysis::StapleContact> staple_contacts(const System& system, const Model& model) {
  std::vector<analysis::StapleContact> contacts;
  const SphereContactTerm* term = model.sphere_contacts();
  if (!term) return contacts;
  const std::vector<double> normal_force = term->normal_forces(system.spheres);
  const PairList& pairs = term->pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = system.spheres.particle[pairs[k].first], b = system.spheres.particle[pairs[k].second];
    if (a != b && normal_force[k] > 0) contacts.push_back({a, b, normal_force[k]});
  }
  return contacts;
}

std::vector<double> bond_axial_forces(const System& system) {
  std::vector<double> force;
  force.reserve(system.bonds.size());
  for (const Bond& b : system.bonds) force.push_back(bond_axial_force(b, system.spheres.x[b.i], system.spheres.x[b.j]));
  return force;
}

StateAnalysis analyse_state(const System& system, const Model& model, double pinball_radius) {
  StateAnalysis a;
  a.entanglement = analysis::entanglement(system, analysis::staple_vertices(system), pinball_radius);
  a.histogram = analysis::entanglement_histogram(a.entanglement.count);
  a.staple_force = analysis::staple_forces(system, bond_axial_forces(system));
  a.distribution = analysis::force_distribution(a.staple_force);
  a.burr = analysis::fit_burr(a.distribution.x);
  a.chains = analysis::force_chains(a.staple_force, staple_contacts(system, model), kChainForceShare, kBearingFraction);
  return a;
}

}  // namespace tangle
