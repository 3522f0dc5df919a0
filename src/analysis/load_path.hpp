#pragma once
// Whether a load path joins two boundaries through a packing: a chain of touching particles
// from one that touches the first boundary to one that touches the second (breadth-first over
// the contact graph, O(particles + contacts)).
#include <utility>
#include <vector>

namespace tangle::analysis {

/// Particles 0 .. n-1; `from` and `to` flag those touching each end; `contacts` are the pairs of
/// particles that touch. True when some chain of contacts joins a `from` particle to a `to` one
/// (a particle flagged both is a chain by itself).
bool joined(std::size_t n, const std::vector<char>& from, const std::vector<char>& to,
            const std::vector<std::pair<int, int>>& contacts);

}  // namespace tangle::analysis
