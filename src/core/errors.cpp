#include "src/core/errors.hpp"

namespace tangle {
void invariant_failed(const char* expr, const char* file, int line, const std::string& msg) {
  throw InvariantError(msg + " (check '" + expr + "' failed at " + file + ":" + std::to_string(line) + ")");
}
}  // namespace tangle
