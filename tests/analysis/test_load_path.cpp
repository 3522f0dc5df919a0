#include <gtest/gtest.h>

#include "src/analysis/load_path.hpp"
#include "src/core/errors.hpp"

namespace tangle::analysis {
namespace {

// Two chains of particles, 0-1-2 touching the first boundary at 0, and 3-4 touching the second
// at 4: not joined until a contact links them; a particle touching both is a path by itself.
TEST(LoadPath, JoinedOnlyThroughAChainOfContacts) {
  const std::vector<char> from = {1, 0, 0, 0, 0}, to = {0, 0, 0, 0, 1};
  std::vector<std::pair<int, int>> contacts = {{0, 1}, {1, 2}, {3, 4}};
  EXPECT_FALSE(joined(5, from, to, contacts));
  contacts.push_back({2, 3});
  EXPECT_TRUE(joined(5, from, to, contacts));
  EXPECT_TRUE(joined(2, {1, 0}, {1, 0}, {}));
  EXPECT_FALSE(joined(2, {0, 0}, {1, 1}, {{0, 1}})) << "nothing touches the first boundary";
  EXPECT_THROW(joined(2, {1, 0}, {0, 1}, {{0, 2}}), InvariantError);
}

}  // namespace
}  // namespace tangle::analysis
