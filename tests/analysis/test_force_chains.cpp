#include <gtest/gtest.h>

#include "src/analysis/force_chains.hpp"
#include "src/core/errors.hpp"

namespace tangle::analysis {
namespace {

// 24 staples: 0, 1, 5, 6 carry 10 each and the 20 others 3 (total 100): the chain staples
// are those four (30 < 100/3 <= 40).
std::vector<double> four_loaded_staples() {
  std::vector<double> f(24, 3.0);
  for (int s : {0, 1, 5, 6}) f[s] = 10.0;
  return f;
}

TEST(ForceChains, TwoSeparateClustersGiveTwoChains) {
  const std::vector<double> f = four_loaded_staples();
  // 0-1 and 5-6 press; 1-2 joins a chain staple to one that is not; 0-5 barely touches
  // (below 1e-3 of the mean normal force, about 3.2), so it does not bear load.
  std::vector<StapleContact> contacts{{0, 1, 5.0}, {5, 6, 4.0}, {1, 2, 5.0}, {0, 5, 1e-4}, {3, 4, 2.0}, {7, 8, 3.0}};
  ForceChains chains = force_chains(f, contacts);
  EXPECT_EQ(chains.staples, (std::vector<int>{0, 1, 5, 6}));
  EXPECT_EQ(chains.chains, (std::vector<std::vector<int>>{{0, 1}, {5, 6}}));

  contacts[3].normal_force = 1.0;  // now 0-5 bears load: one chain
  chains = force_chains(f, contacts);
  EXPECT_EQ(chains.chains, (std::vector<std::vector<int>>{{0, 1, 5, 6}}));
}

TEST(ForceChains, AnIsolatedChainStapleIsAChainOfOne) {
  const std::vector<double> f = four_loaded_staples();
  const ForceChains chains = force_chains(f, {{0, 1, 1.0}, {1, 5, 1.0}, {6, 6, 9.0}});
  EXPECT_EQ(chains.chains, (std::vector<std::vector<int>>{{0, 1, 5}, {6}}));
}

TEST(LoadBearing, ThresholdOnTheMeanPressingForce) {
  // Mean of the pressing contacts 6.004 / 5; threshold 1.2008e-3.
  const std::vector<StapleContact> contacts{{0, 1, 2}, {1, 2, 2}, {2, 3, 2}, {3, 4, 0.001}, {4, 5, 0.003},
                                            {5, 6, 0},  {6, 7, -1}, {7, 7, 5}};
  EXPECT_EQ(load_bearing(contacts), (std::vector<bool>{true, true, true, false, true, false, false, false}));
  EXPECT_EQ(load_bearing(contacts, 0.0), (std::vector<bool>{true, true, true, true, true, false, false, false}));
  EXPECT_THROW(load_bearing(contacts, -1.0), InputError);
  EXPECT_TRUE(load_bearing({}).empty());
}

TEST(ChainClasses, BornPersistentDyingAndTransient) {
  const std::vector<std::vector<int>> states{{1, 2, 3}, {5, 4, 3, 2}, {3, 5, 6}};
  const auto classes = classify_chain_staples(states);
  using C = ChainClass;
  ASSERT_EQ(classes.size(), 3u);
  // First state: nothing is born; 1 leaves at the next state.
  EXPECT_EQ(classes[0], (std::vector<C>{C::Dying, C::Persistent, C::Persistent}));
  // Middle state, in its own order 5, 4, 3, 2.
  EXPECT_EQ(classes[1], (std::vector<C>{C::Born, C::Transient, C::Persistent, C::Dying}));
  // Last state: nothing dies; 6 has just joined.
  EXPECT_EQ(classes[2], (std::vector<C>{C::Persistent, C::Persistent, C::Born}));
}

TEST(ChainClasses, ASingleStateIsPersistentAndRepeatsAreRefused) {
  EXPECT_EQ(classify_chain_staples({{4, 2}}),
            (std::vector<std::vector<ChainClass>>{{ChainClass::Persistent, ChainClass::Persistent}}));
  EXPECT_THROW(classify_chain_staples({{1, 1}}), InvariantError);
}

TEST(ForceChains, EmptyAndUnloadedStates) {
  const ForceChains none = force_chains({}, {});
  EXPECT_TRUE(none.staples.empty());
  EXPECT_TRUE(none.chains.empty());
  const ForceChains unloaded = force_chains({0, -1, 0}, {{0, 1, 2.0}});
  EXPECT_TRUE(unloaded.staples.empty());
  EXPECT_TRUE(unloaded.chains.empty());
  EXPECT_TRUE(classify_chain_staples({}).empty());
  EXPECT_EQ(classify_chain_staples({{}, {}}), (std::vector<std::vector<ChainClass>>{{}, {}}));
  EXPECT_THROW(force_chains({1, 2}, {{0, 2, 1.0}}), InvariantError);
}

}  // namespace
}  // namespace tangle::analysis
