#include "src/core/state.hpp"

#include <algorithm>

#include "src/core/errors.hpp"

namespace tangle {

void Spheres::resize(std::size_t n) {
  x.resize(n, Vec3::Zero());
  q.resize(n, Quat::Identity());
  v.resize(n, Vec3::Zero());
  omega.resize(n, Vec3::Zero());
  radius.resize(n, 0.0);
  mass.resize(n, 0.0);
  inertia.resize(n, 0.0);
  particle.resize(n, -1);
}

std::uint64_t ContactExclusions::key(int i, int j) {
  if (i > j) std::swap(i, j);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
         static_cast<std::uint32_t>(j);
}

void ContactExclusions::add(int i, int j) {
  TANGLE_CHECK(i != j && i >= 0 && j >= 0, "exclusion pair must join two distinct spheres");
  keys_.push_back(key(i, j));
}

void ContactExclusions::finalize() {
  std::sort(keys_.begin(), keys_.end());
  keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
}

bool ContactExclusions::excluded(int i, int j) const {
  return std::binary_search(keys_.begin(), keys_.end(), key(i, j));
}

}  // namespace tangle
