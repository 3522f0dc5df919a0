#include "src/analysis/load_path.hpp"

#include <queue>

#include "src/core/errors.hpp"

namespace tangle::analysis {

bool joined(std::size_t n, const std::vector<char>& from, const std::vector<char>& to,
            const std::vector<std::pair<int, int>>& contacts) {
  TANGLE_CHECK(from.size() == n && to.size() == n, "load path: one flag per particle");
  std::vector<std::vector<int>> neighbours(n);
  for (const auto& [a, b] : contacts) {
    TANGLE_CHECK(a >= 0 && b >= 0 && std::size_t(a) < n && std::size_t(b) < n, "load path: a contact of no particle");
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  std::vector<char> seen(from);
  std::queue<int> next;
  for (std::size_t i = 0; i < n; ++i)
    if (from[i]) next.push(static_cast<int>(i));
  while (!next.empty()) {
    const int i = next.front();
    next.pop();
    if (to[i]) return true;
    for (int j : neighbours[i])
      if (!seen[j]) {
        seen[j] = 1;
        next.push(j);
      }
  }
  return false;
}

}  // namespace tangle::analysis
