#include "src/analysis/staple_forces.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle::analysis {
namespace {

double tension(double force) { return std::max(force, 0.0); }

/// Staple indices by decreasing tensile force, ties in index order.
std::vector<int> ranking_by_tension(const std::vector<double>& staple_force) {
  for (double f : staple_force) TANGLE_CHECK(std::isfinite(f), "non-finite staple force");
  std::vector<int> order(staple_force.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return tension(staple_force[a]) > tension(staple_force[b]); });
  return order;
}

double total_tension(const std::vector<double>& staple_force) {
  double total = 0;
  for (double f : staple_force) total += tension(f);
  return total;
}

}  // namespace

std::vector<double> staple_forces(const System& system, const std::vector<double>& bond_axial_force) {
  TANGLE_CHECK(bond_axial_force.size() == system.bonds.size(), "one axial force per bond is needed");
  std::vector<double> force(system.particles.size(), 0.0);
  for (std::size_t p = 0; p < system.particles.size(); ++p) {
    const Particle& particle = system.particles[p];
    if (particle.bond_count == 0) continue;
    double sum = 0;
    for (int b = particle.first_bond; b < particle.first_bond + particle.bond_count; ++b) sum += bond_axial_force[b];
    force[p] = sum / particle.bond_count;
  }
  return force;
}

std::vector<int> most_loaded(const std::vector<double>& staple_force, double fraction) {
  if (!(fraction > 0 && fraction <= 1))
    throw InputError("most loaded staples: force fraction " + number_text(fraction) + " must be in (0, 1]");
  const std::vector<int> order = ranking_by_tension(staple_force);
  const double target = fraction * total_tension(staple_force) * (1 - 1e-12);
  std::vector<int> set;
  double carried = 0;
  for (int s : order) {
    if (carried >= target || tension(staple_force[s]) == 0) break;
    set.push_back(s);
    carried += tension(staple_force[s]);
  }
  return set;
}

ForceDistribution force_distribution(const std::vector<double>& staple_force) {
  ForceDistribution out;
  const std::size_t n = staple_force.size();
  if (n == 0) return out;
  out.mean = std::accumulate(staple_force.begin(), staple_force.end(), 0.0) / n;
  const auto below = std::count_if(staple_force.begin(), staple_force.end(), [&](double f) { return f < out.mean; });
  out.fraction_below_mean = double(below) / n;
  if (out.mean > 0) {
    out.x = staple_force;
    for (double& x : out.x) x /= out.mean;
    std::sort(out.x.begin(), out.x.end());
    for (std::size_t i = 0; i < n; ++i) out.cdf.push_back(double(i + 1) / n);
  }

  const double total = total_tension(staple_force);
  if (total == 0) return out;
  const std::vector<int> order = ranking_by_tension(staple_force);
  double carried = 0;
  out.staple_fraction.push_back(0);
  out.force_fraction.push_back(0);
  for (std::size_t k = 0; k < n; ++k) {
    carried += tension(staple_force[order[k]]);
    out.staple_fraction.push_back(double(k + 1) / n);
    out.force_fraction.push_back(carried / total);
  }
  out.half_force_fraction = double(most_loaded(staple_force, 0.5).size()) / n;
  return out;
}

}  // namespace tangle::analysis
