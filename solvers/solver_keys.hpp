#pragma once
// The keys of [solver] (docs/design.md §5, §6): the solution path and its settings. The
// explicit and quasi-static options take their defaults from these keys and check their
// values against them, so each setting has one default and one set of bounds.
#include <optional>
#include <string>
#include <vector>

#include "src/scene/schema.hpp"

namespace tangle {

void add_solver_keys(schema::Schema& schema);

/// The key solver.NAME (InvariantError when it is not declared).
const schema::Key& solver_key(const std::string& name);

/// A solver option that is out of its bounds: its key ("solver.tolerance") or, for an internal
/// option that is no scene key, its owner and name ("newton option rtol"); its value as text,
/// what is wrong and its unit.
struct OptionProblem {
  std::string key, value, what, unit;
  bool scene_key = true;
  /// "key 'solver.tolerance' = 2: must be in (0, 1) [-]", "newton option rtol = 0: must be > 0"
  std::string text() const;
};

/// Appends a problem when `value` is outside the bounds of solver.NAME.
void check_solver_option(const std::string& name, double value, std::vector<OptionProblem>& problems);

/// Appends a problem when the internal option `owner` `name` is not finite or is outside
/// [min, max] (each bound open or closed, as a scene key's; schema::open, schema::closed).
void check_internal_option(const std::string& owner, const std::string& name, double value,
                           std::optional<schema::Bound> min, std::optional<schema::Bound> max,
                           std::vector<OptionProblem>& problems);

/// Throws InputError listing the problems, if any.
void throw_option_problems(const std::vector<OptionProblem>& problems);

}  // namespace tangle
