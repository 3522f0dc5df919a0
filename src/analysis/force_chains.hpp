#pragma once
// Force chains: the most loaded staples, how they connect, and how they come and go.
//
// Chain staples of a state: the smallest set of the most loaded staples whose tensile
// forces sum to at least a share (one third) of the total tensile force (most_loaded()).
// Load-bearing contact: a contact between two different staples whose normal force exceeds
// a small fraction (1e-3) of the mean normal force over the state's contacts that press
// (normal force > 0); each listed contact is judged on its own. Chains: the connected
// components of the chain staples through load-bearing contacts between chain staples; a
// chain staple with no such contact is a chain of one staple.
//
// Classes of a chain staple of state k, against states k-1 and k+1: born when it was not a
// chain staple at k-1, dying when it is not one at k+1, transient when both (it joins and
// leaves at once), persistent otherwise (a chain staple at k-1, k and k+1). The first state
// has no predecessor and the last no successor: a missing state counts as holding the staple,
// so nothing is born at the first state and nothing dies at the last.
#include <vector>

namespace tangle::analysis {

/// A contact between particles a and b pressing with normal_force [N].
struct StapleContact {
  int a = -1, b = -1;
  double normal_force = 0;
};

struct ForceChains {
  std::vector<int> staples;              ///< chain staples, ascending
  std::vector<std::vector<int>> chains;  ///< components, largest first (ties: smallest staple), ascending
};

/// Which contacts are load-bearing: normal force > bearing_fraction (>= 0, else InputError)
/// times the mean normal force of the pressing contacts; never a contact of a staple with itself.
std::vector<bool> load_bearing(const std::vector<StapleContact>& contacts, double bearing_fraction = 1e-3);

/// Chain staples and chains of one state from its staple forces F_i (tension positive) and
/// staple contacts (particle indices into staple_force).
ForceChains force_chains(const std::vector<double>& staple_force, const std::vector<StapleContact>& contacts,
                         double force_share = 1.0 / 3, double bearing_fraction = 1e-3);

enum class ChainClass { Born, Persistent, Dying, Transient };

/// Class of each chain staple of each state, parallel to chain_staples (a sequence of states,
/// each a set of staple indices without repeats).
std::vector<std::vector<ChainClass>> classify_chain_staples(const std::vector<std::vector<int>>& chain_staples);

}  // namespace tangle::analysis
