#pragma once
// Three tiers of errors:
//  1. user input  -> throw InputError naming the key/value/file/line (CLI exits 2);
//  2. invariants  -> TANGLE_CHECK, always on, throws InvariantError (CLI exits 1);
//  3. hot loops   -> TANGLE_DEBUG_ASSERT, compiled out with NDEBUG.
#include <cassert>
#include <stdexcept>
#include <string>

namespace tangle {

/// Bad scene or command-line input. what() is the full user-facing message.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A broken invariant or a failed run (a bug, or a solver that cannot go on).
class InvariantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void invariant_failed(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace tangle

#define TANGLE_CHECK(cond, msg)                                              \
  do {                                                                       \
    if (!(cond)) ::tangle::invariant_failed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)

#define TANGLE_DEBUG_ASSERT(cond) assert(cond)
