#pragma once
// Neighbour search for sphere-sphere contact: a Verlet list with a skin, built from a
// dense cell grid (counting sort, O(N + cells)). Pairs are i < j and sorted, so the list
// is deterministic; only pairs that System::may_contact allows are kept.
#include <utility>
#include <vector>

#include "src/core/state.hpp"

namespace tangle {

using SpherePair = std::pair<int, int>;

/// True when some point x[i] is farther than `distance` [m] from x0[i] (arrays of one size).
/// The scan runs on every thread for large arrays: it is a full pass over the state each step.
bool moved_beyond(const std::vector<Vec3>& x, const std::vector<Vec3>& x0, double distance);

class NeighbourList {
 public:
  /// skin: extra distance [m] beyond touching within which pairs are listed; self_contact:
  /// whether spheres of one particle may touch (System::may_contact).
  explicit NeighbourList(double skin, bool self_contact = true);

  /// Lists every allowed pair with |x_i - x_j| < r_i + r_j + skin, at the system's state.
  void build(const System& system);
  /// The same at the state s of the system's spheres.
  void build(const System& system, const Spheres& s);
  /// True when some sphere moved more than skin/2 since the last build (or never built).
  bool needs_rebuild(const Spheres& spheres) const;
  /// Rebuilds when needed; returns whether it did.
  bool update(const System& system);

  const std::vector<SpherePair>& pairs() const { return pairs_; }
  double skin() const { return skin_; }
  long builds() const { return builds_; }
  /// The positions at the last build (the rebuild criterion's reference).
  const std::vector<Vec3>& positions_at_build() const { return x_at_build_; }
  /// Takes the list of a saved run as it was: its pairs, build positions and build count.
  void restore(std::vector<SpherePair> pairs, std::vector<Vec3> positions_at_build, long builds);

 private:
  double skin_;
  bool self_contact_;
  std::vector<SpherePair> pairs_;
  std::vector<Vec3> x_at_build_;
  long builds_ = 0;
};

/// Pairs (i, j), i < j, of points no farther apart than radius, sorted; by a cell list (a
/// sorted cell key per point), linear in the number of points whatever their extent.
std::vector<std::pair<int, int>> pairs_within(const std::vector<Vec3>& points, double radius);

/// Reference O(N^2) search with the same criterion, for tests.
std::vector<SpherePair> brute_force_pairs(const System& system, double skin, bool self_contact = true);

}  // namespace tangle
