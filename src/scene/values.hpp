#pragma once
// The validated values of one entry of a scene section (one [table], one [section.NAME] or one
// [[array]] element), typed by the schema and with every default filled in. Each layer reads
// the sections it declared from these (docs/design.md §8.3).
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "src/core/types.hpp"

namespace tangle {

using SceneValue = std::variant<double, std::int64_t, bool, std::string, Vec3, std::vector<Vec3>, std::vector<std::string>>;

class ValueTable {
 public:
  ValueTable() = default;
  /// prefix: the key path of the entry with a trailing dot ("solver.", "particles[2].",
  /// "shapes.staple."); line: where the entry starts in the scene file (0 when it has no place).
  ValueTable(std::string prefix, std::size_t line) : prefix_(std::move(prefix)), line_(line) {}

  void set(const std::string& name, SceneValue value) { values_[name] = std::move(value); }
  bool has(const std::string& name) const { return values_.count(name) > 0; }

  // Accessors of a key the schema declared with that type (InvariantError otherwise: the
  // loader has validated the entry, so a wrong access is a defect of the caller).
  double number(const std::string& name) const;  ///< Float (or Int) key
  std::int64_t integer(const std::string& name) const;
  bool flag(const std::string& name) const;
  const std::string& text(const std::string& name) const;  ///< String or Enum key
  const Vec3& vec(const std::string& name) const;
  const std::vector<Vec3>& points(const std::string& name) const;
  const std::vector<std::string>& strings(const std::string& name) const;

  /// The full key path of one of its keys: prefix + name ("particles[2].position").
  std::string key(const std::string& name) const { return prefix_ + name; }
  const std::string& prefix() const { return prefix_; }
  std::size_t line() const { return line_; }
  const std::map<std::string, SceneValue>& values() const { return values_; }

 private:
  const SceneValue& at(const std::string& name) const;
  std::string prefix_;
  std::size_t line_ = 0;
  std::map<std::string, SceneValue> values_;
};

}  // namespace tangle
