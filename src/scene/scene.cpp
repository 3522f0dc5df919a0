#include "src/scene/scene.hpp"

#include <algorithm>
#include <tuple>

#include "src/core/text.hpp"
#include "src/scene/schema.hpp"

namespace tangle {
namespace {

/// The key path one level up: "a.b[2].c" -> "a.b[2]" -> "a.b" -> "a" -> "".
std::string parent_key(const std::string& key) {
  const std::size_t cut = key.find_last_of(".[");
  return cut == std::string::npos ? std::string() : key.substr(0, cut);
}

}  // namespace

std::string key_problem_text(const std::string& source, const KeyPlace& place, const std::string& key,
                             const std::string& what, const std::string& unit) {
  const std::string where = place.from_set ? std::string("--set")
                                           : source + ":" + std::to_string(std::max<std::uint32_t>(place.line, 1)) +
                                                 ":" + std::to_string(std::max<std::uint32_t>(place.column, 1));
  return where + ": key '" + shortened(key, kEchoedLength) +
         "' = " + (place.value.empty() ? "(missing)" : shortened(place.value, kEchoedLength)) + ": " + what +
         (unit.empty() ? "" : " [" + unit + "]");
}

std::string unknown_name_text(const std::string& what, const std::string& name, const std::vector<std::string>& defined) {
  const std::string near = schema::closest(name, defined);
  std::string list;
  for (std::size_t i = 0; i < defined.size() && i < 8; ++i) list += (i ? ", " : "") + defined[i];
  if (defined.empty()) list = "none";
  if (defined.size() > 8) list += ", ...";
  return "no " + what + " named \"" + name + "\"" + (near.empty() ? "" : " (did you mean \"" + near + "\"?)") +
         ", defined: " + list;
}

const ValueTable* SceneSpec::table(const std::string& section) const {
  const auto it = sections.find(section);
  return it == sections.end() || it->second.empty() ? nullptr : &it->second.front();
}

const std::vector<ValueTable>& SceneSpec::entries(const std::string& section) const {
  static const std::vector<ValueTable> none;
  const auto it = sections.find(section);
  return it == sections.end() ? none : it->second;
}

InputError SceneSpec::error(const std::string& key, const std::string& what, const std::string& unit,
                            const std::string& value) const {
  KeyPlace place;
  const auto exact = places.find(key);
  if (exact != places.end()) {
    place = exact->second;
  } else {
    for (std::string up = parent_key(key); !up.empty(); up = parent_key(up))
      if (const auto it = places.find(up); it != places.end()) {
        place = it->second;
        place.value.clear();
        break;
      }
  }
  if (!value.empty()) place.value = value;
  return InputError(key_problem_text(source, place, key, what, unit));
}

void SceneProblems::add(const KeyPlace& place, std::string text) { problems_.push_back({place, std::move(text)}); }

void SceneProblems::add(const SceneSpec& scene, const std::string& key, const std::string& what,
                        const std::string& unit, const std::string& value) {
  KeyPlace place;
  for (std::string k = key; !k.empty(); k = parent_key(k))
    if (const auto it = scene.places.find(k); it != scene.places.end()) {
      place = it->second;
      break;
    }
  add(place, scene.error(key, what, unit, value).what());
}

void SceneProblems::throw_if_any() const {
  if (problems_.empty()) return;
  std::vector<Problem> sorted = problems_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Problem& a, const Problem& b) {
    if (a.place.from_set != b.place.from_set) return a.place.from_set;
    return std::tie(a.place.line, a.place.column) < std::tie(b.place.line, b.place.column);
  });
  constexpr std::size_t kMax = 25;
  std::string msg;
  for (std::size_t i = 0; i < sorted.size() && i < kMax; ++i) msg += (i ? "\n" : "") + sorted[i].text;
  if (sorted.size() > kMax) msg += "\n... and " + std::to_string(sorted.size() - kMax) + " more problems";
  throw InputError(msg);
}

}  // namespace tangle
