#include "src/analysis/force_chains.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "src/analysis/staple_forces.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle::analysis {
namespace {

/// Union-find over 0 .. n-1 with path halving; the smaller index is the root of a union.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

bool holds(const std::vector<int>& sorted, int staple) {
  return std::binary_search(sorted.begin(), sorted.end(), staple);
}

ChainClass classify(bool before, bool after) {
  if (!before && !after) return ChainClass::Transient;
  if (!before) return ChainClass::Born;
  if (!after) return ChainClass::Dying;
  return ChainClass::Persistent;
}

}  // namespace

std::vector<bool> load_bearing(const std::vector<StapleContact>& contacts, double bearing_fraction) {
  if (!(bearing_fraction >= 0 && std::isfinite(bearing_fraction)))
    throw InputError("load-bearing contacts: fraction " + number_text(bearing_fraction) +
                     " must be finite and non-negative");
  double sum = 0;
  int pressing = 0;
  for (const StapleContact& c : contacts) {
    TANGLE_CHECK(std::isfinite(c.normal_force), "non-finite contact normal force");
    if (c.normal_force > 0) {
      sum += c.normal_force;
      ++pressing;
    }
  }
  const double threshold = pressing > 0 ? bearing_fraction * sum / pressing : 0;
  std::vector<bool> bearing(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k)
    bearing[k] = contacts[k].a != contacts[k].b && contacts[k].normal_force > threshold;
  return bearing;
}

ForceChains force_chains(const std::vector<double>& staple_force, const std::vector<StapleContact>& contacts,
                         double force_share, double bearing_fraction) {
  const int n = static_cast<int>(staple_force.size());
  ForceChains out;
  out.staples = most_loaded(staple_force, force_share);
  std::sort(out.staples.begin(), out.staples.end());

  const std::vector<bool> bearing = load_bearing(contacts, bearing_fraction);
  DisjointSets sets(n);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const StapleContact& c = contacts[k];
    TANGLE_CHECK(c.a >= 0 && c.a < n && c.b >= 0 && c.b < n,
                 "contact between staples " + std::to_string(c.a) + " and " + std::to_string(c.b) + " out of range");
    if (bearing[k] && holds(out.staples, c.a) && holds(out.staples, c.b)) sets.unite(c.a, c.b);
  }

  // Chain staples in ascending order land in their chain in ascending order.
  std::vector<int> chain_of(n, -1);
  for (int s : out.staples) {
    const int root = sets.find(s);
    if (chain_of[root] < 0) {
      chain_of[root] = static_cast<int>(out.chains.size());
      out.chains.emplace_back();
    }
    out.chains[chain_of[root]].push_back(s);
  }
  std::stable_sort(out.chains.begin(), out.chains.end(),
                   [](const std::vector<int>& a, const std::vector<int>& b) { return a.size() > b.size(); });
  return out;
}

std::vector<std::vector<ChainClass>> classify_chain_staples(const std::vector<std::vector<int>>& chain_staples) {
  std::vector<std::vector<int>> sorted = chain_staples;
  for (std::vector<int>& state : sorted) {
    std::sort(state.begin(), state.end());
    TANGLE_CHECK(std::adjacent_find(state.begin(), state.end()) == state.end(),
                 "a staple is listed twice in one state's chain staples");
  }
  const std::size_t states = chain_staples.size();
  std::vector<std::vector<ChainClass>> classes(states);
  for (std::size_t k = 0; k < states; ++k)
    for (int s : chain_staples[k]) {
      const bool before = k == 0 || holds(sorted[k - 1], s);
      const bool after = k + 1 == states || holds(sorted[k + 1], s);
      classes[k].push_back(classify(before, after));
    }
  return classes;
}

}  // namespace tangle::analysis
