#include "src/scene/values.hpp"

#include "src/core/errors.hpp"

namespace tangle {
namespace {

template <class T>
const T& get(const SceneValue& v, const std::string& key, const char* type) {
  const T* p = std::get_if<T>(&v);
  TANGLE_CHECK(p != nullptr, "scene key '" + key + "' is not " + type);
  return *p;
}

}  // namespace

const SceneValue& ValueTable::at(const std::string& name) const {
  const auto it = values_.find(name);
  TANGLE_CHECK(it != values_.end(), "scene key '" + key(name) + "' has no value");
  return it->second;
}

double ValueTable::number(const std::string& name) const {
  const SceneValue& v = at(name);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return get<double>(v, key(name), "a number");
}

std::int64_t ValueTable::integer(const std::string& name) const { return get<std::int64_t>(at(name), key(name), "an integer"); }
bool ValueTable::flag(const std::string& name) const { return get<bool>(at(name), key(name), "a bool"); }
const std::string& ValueTable::text(const std::string& name) const { return get<std::string>(at(name), key(name), "text"); }
const Vec3& ValueTable::vec(const std::string& name) const { return get<Vec3>(at(name), key(name), "a vector"); }
const std::vector<Vec3>& ValueTable::points(const std::string& name) const {
  return get<std::vector<Vec3>>(at(name), key(name), "a list of points");
}
const std::vector<std::string>& ValueTable::strings(const std::string& name) const {
  return get<std::vector<std::string>>(at(name), key(name), "a list of strings");
}

}  // namespace tangle
