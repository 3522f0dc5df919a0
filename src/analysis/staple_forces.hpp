#pragma once
// The force each staple carries and how it is shared among the staples.
//
// F_i is the mean axial force of staple i's bonds, tension positive; the axial force of each
// bond comes from the caller's model. Staples are ranked by the tensile force they carry,
// max(F_i, 0): a compressed staple carries no tensile force. Ties keep particle order.
#include <vector>

#include "src/core/state.hpp"

namespace tangle::analysis {

/// F_i of every particle [N]: the mean of bond_axial_force over its bonds (one value per bond
/// of system.bonds, tension positive); 0 for a particle without bonds.
std::vector<double> staple_forces(const System& system, const std::vector<double>& bond_axial_force);

/// The smallest set of the most loaded staples whose tensile forces sum to at least `fraction`
/// (in (0, 1], else InputError) of the total tensile force, most loaded first. An exact share
/// is reached despite rounding (relative 1e-12). Empty when no staple is in tension.
std::vector<int> most_loaded(const std::vector<double>& staple_force, double fraction);

struct ForceDistribution {
  double mean = 0;                      ///< F_ave, the mean of F_i; 0 when no staple
  std::vector<double> x;                ///< x_i = F_i / F_ave, ascending; empty unless F_ave > 0
  std::vector<double> cdf;              ///< empirical CDF at x: (i + 1) / n for x[i]
  double fraction_below_mean = 0;       ///< fraction of staples with F_i < F_ave
  std::vector<double> staple_fraction;  ///< k / n for k = 0 .. n: the k most loaded staples
  std::vector<double> force_fraction;   ///< their share of the total tensile force
  double half_force_fraction = 0;       ///< smallest staple fraction carrying half of it
};

/// Distribution of the staple forces. The force-fraction curve and the half-force fraction
/// are empty and 0 when no staple is in tension; equal forces give the diagonal.
ForceDistribution force_distribution(const std::vector<double>& staple_force);

}  // namespace tangle::analysis
