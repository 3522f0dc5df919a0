// Scene loading: parse (toml++), apply --set overrides, validate against the schema, fill
// defaults, check the cross references of the scene layer's sections, then fill SceneSpec (its
// typed sections, every entry as a ValueTable, the places of the keys) and its resolved TOML.
#include "src/scene/scene_loader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <sys/stat.h>

#include <toml++/toml.h>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

using schema::Derivation;
using schema::Key;
using schema::Layout;
using schema::Presence;
using schema::Schema;
using schema::Section;
using schema::Type;
using schema::kLargestCount;

// ---------------------------------------------------------------- value text

/// The shortest text that reads back as exactly v, as a TOML float: fixed notation for
/// 1e-4 <= |v| < 1e6, else d.ddde<exp>.
std::string float_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0) return std::signbit(v) ? "-0.0" : "0.0";
  const int digits = round_trip_digits(v);
  const std::string sci = format("%.*e", digits - 1, v);
  const std::size_t e = sci.find('e');
  const int exponent = std::stoi(sci.substr(e + 1));
  std::string s;
  if (exponent >= -4 && exponent < 6) {
    s = format("%.*f", std::max(0, digits - 1 - exponent), v);
  } else {
    s = sci.substr(0, e) + "e" + std::to_string(exponent);
  }
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

bool is_bare_key(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  return true;
}

std::string key_text(std::string_view k) { return is_bare_key(k) ? std::string(k) : quoted(k); }

/// A node as an inline TOML value (tables inline), for messages and the resolved scene.
std::string value_text(const toml::node& n) {
  if (auto* s = n.as_string()) return quoted(s->get());
  if (auto* f = n.as_floating_point()) return float_text(f->get());
  if (auto* i = n.as_integer()) return std::to_string(i->get());
  if (auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t k = 0; k < a->size(); ++k) s += (k ? ", " : "") + value_text(*a->get(k));
    return s + "]";
  }
  if (auto* t = n.as_table()) {
    std::string s = "{";
    bool first = true;
    for (auto&& [k, v] : *t) {
      s += std::string(first ? " " : ", ") + key_text(k.str()) + " = " + value_text(v);
      first = false;
    }
    return s + (first ? "}" : " }");
  }
  std::ostringstream os;
  os << toml::toml_formatter(n);
  return os.str();
}

// ---------------------------------------------------------------- diagnostics

/// Collects problems; every one names where it is, the key, the value and what is wrong.
class Diagnostics {
 public:
  explicit Diagnostics(std::string source) : source_(std::move(source)) {}

  /// Marks a node (and everything inside it) as coming from --set.
  void mark_override(const toml::node* n) {
    if (!n) return;
    overrides_.insert(n);
    if (auto* t = n->as_table())
      for (auto&& [k, v] : *t) mark_override(&v);
    if (auto* a = n->as_array())
      for (auto& v : *a) mark_override(&v);
  }

  bool from_set(const toml::node* n) const { return n && overrides_.count(n); }

  /// A problem with `node` (or, when it has no place in the file, with `fallback`).
  void add_value(const toml::node* node, const toml::node* fallback, const std::string& key,
                 const std::string& value, const std::string& what, const std::string& unit = "") {
    KeyPlace place;
    auto placed = [&](const toml::node* n) { return n && !overrides_.count(n) && n->source().begin.line > 0; };
    if (from_set(node) || (!placed(node) && from_set(fallback))) {
      place.from_set = true;
    } else if (const toml::node* at = placed(node) ? node : placed(fallback) ? fallback : nullptr) {
      place.line = at->source().begin.line;
      place.column = at->source().begin.column;
    }
    place.value = value;
    problems_.add(place, key_problem_text(source_, place, key, what, unit));
  }

  void add(const toml::node* node, const toml::node* fallback, const std::string& key, const std::string& what,
           const std::string& unit = "") {
    add_value(node, fallback, key, node ? value_text(*node) : "(missing)", what, unit);
  }

  void throw_if_any() const { problems_.throw_if_any(); }

 private:
  std::string source_;
  SceneProblems problems_;
  std::set<const toml::node*> overrides_;
};

// ---------------------------------------------------------------- overrides

struct PathPart {
  std::string name;          // empty for an index
  std::ptrdiff_t index = -1;  // >= 0 for [i]
};

bool split_path(const std::string& path, std::vector<PathPart>& parts) {
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) return false;
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (digits.size() > 9 ||
          !std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
        return false;
      parts.push_back({"", std::stol(digits)});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    std::size_t end = path.find_first_of(".[", i);
    if (end == std::string::npos) end = path.size();
    const std::string name = path.substr(i, end - i);
    if (!is_bare_key(name)) return false;
    parts.push_back({name, -1});
    i = end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) return false;
    }
  }
  return !parts.empty();
}

std::string trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const std::size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> section_names(const Schema& sch) {
  std::vector<std::string> out;
  for (const Section& s : sch.sections()) out.push_back(s.name);
  return out;
}

std::vector<std::string> key_names(const Schema& sch, const std::string& section) {
  std::vector<std::string> out;
  for (const Key* k : sch.section_keys(section)) out.push_back(k->name);
  return out;
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates, const std::string& prefix) {
  const std::string c = schema::closest(word, candidates);
  return c.empty() ? "" : " (did you mean '" + prefix + c + "'?)";
}

[[noreturn]] void bad_override(const std::string& key, const std::string& value, const std::string& what) {
  throw InputError("--set: key '" + shortened(key, kEchoedLength) + "' = " + shortened(value, kEchoedLength) + ": " +
                   what);
}

/// Applies one `KEY=VALUE` override to the parsed scene.
void apply_override(const Schema& sch, toml::table& root, const std::string& text, Diagnostics& diag) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError("--set: '" + shortened(text, kEchoedLength) + "' is not KEY=VALUE (e.g. --set contact.friction=0.5)");
  const std::string key = trim(text.substr(0, eq)), raw = trim(text.substr(eq + 1));
  const std::string shown = raw.empty() ? "(empty)" : raw;

  std::vector<PathPart> parts;
  if (!split_path(key, parts) || parts[0].name.empty())
    bad_override(key, shown, "not a key path (e.g. shapes.staple.theta or particles[0].position)");
  const Section* section = sch.find_section(parts[0].name);
  if (!section) bad_override(key, shown, "unknown section" + suggestion(parts[0].name, section_names(sch), ""));

  // Expected form: section.key, section.NAME.key or section[i].key.
  const std::size_t expect = section->layout == Layout::Table ? 2 : 3;
  const bool entry_ok = section->layout == Layout::Table ||
                        (parts.size() > 1 && (section->layout == Layout::NamedTables ? !parts[1].name.empty()
                                                                                       : parts[1].index >= 0));
  if (parts.size() != expect || !entry_ok || parts.back().name.empty()) {
    const std::string form = section->layout == Layout::Table         ? section->name + ".KEY"
                             : section->layout == Layout::NamedTables ? section->name + ".NAME.KEY"
                                                                      : section->name + "[INDEX].KEY";
    bad_override(key, shown, "a key of [" + section->name + "] is set as " + form);
  }
  const std::string& leaf = parts.back().name;
  if (!sch.find_key(section->name, leaf)) {
    std::string prefix = key.substr(0, key.size() - leaf.size());
    bad_override(key, shown, "unknown key" + suggestion(leaf, key_names(sch, section->name), prefix));
  }

  // The value: a TOML value, or a bare word taken as a string.
  toml::table parsed;
  if (raw.empty()) bad_override(key, shown, "no value given");
  try {
    parsed = toml::parse(std::string_view("v = " + raw));
  } catch (const toml::parse_error& e) {
    const bool bare = raw.find_first_of(" \t\"'[]{},=#") == std::string::npos;
    if (!bare) bad_override(key, shown, "not a TOML value (" + std::string(e.description()) + ")");
    parsed = toml::table{};
    parsed.insert_or_assign("v", raw);
  }
  toml::node* value = parsed.get("v");

  // Where it goes.
  toml::table* target = nullptr;
  toml::node* sec = root.get(section->name);
  if (section->layout == Layout::ArrayOfTables) {
    toml::array* arr = sec ? sec->as_array() : nullptr;
    const std::size_t n = arr ? arr->size() : 0;
    const auto idx = static_cast<std::size_t>(parts[1].index);
    if (idx >= n)
      bad_override(key, shown, "no such entry: the scene has " + std::to_string(n) + " [[" + section->name + "]]");
    target = arr->get(idx)->as_table();
    if (!target) bad_override(key, shown, "[[" + section->name + "]] entry " + std::to_string(idx) + " is not a table");
  } else {
    if (!sec) {
      root.insert_or_assign(section->name, toml::table{});
      sec = root.get(section->name);
      diag.mark_override(sec);
    }
    target = sec->as_table();
    if (!target) bad_override(key, shown, "[" + section->name + "] is not a table in the scene");
    if (section->layout == Layout::NamedTables) {
      toml::node* entry = target->get(parts[1].name);
      if (!entry) {
        target->insert_or_assign(parts[1].name, toml::table{});
        entry = target->get(parts[1].name);
        diag.mark_override(entry);
      }
      target = entry->as_table();
      if (!target) bad_override(key, shown, section->name + "." + parts[1].name + " is not a table in the scene");
    }
  }
  value->visit([&](auto&& v) { target->insert_or_assign(leaf, v); });
  diag.mark_override(target->get(leaf));
}

// ---------------------------------------------------------------- generic validation

bool is_finite_number(const toml::node& n) {
  if (n.is_integer()) return true;
  if (auto* f = n.as_floating_point()) return std::isfinite(f->get());
  return false;
}

/// The number as a double; integers beyond 2^53 are rounded, not refused.
double to_double(const toml::node& n) {
  if (auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.value<double>().value();
}

/// A vector component a scene admits (schema::kLargestCount).
bool is_coordinate(const toml::node& n) { return is_finite_number(n) && std::abs(to_double(n)) <= kLargestCount; }

bool is_vec3(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) return false;
  for (auto& e : *a)
    if (!is_coordinate(e)) return false;
  return true;
}

Vec3 to_vec3(const toml::node& n) {
  const toml::array& a = *n.as_array();
  return {to_double(*a.get(0)), to_double(*a.get(1)), to_double(*a.get(2))};
}

const toml::node& default_node(const Key& k) {
  static std::map<std::string, toml::table> cache;  // by the default's text
  auto it = cache.find(k.default_toml);
  if (it == cache.end()) it = cache.emplace(k.default_toml, toml::parse(std::string_view("v = " + k.default_toml))).first;
  return *it->second.get("v");
}

/// Checks a number against the key's bounds; returns false and reports when outside.
bool check_bounds(const Key& k, const toml::node& n, const toml::node* entry, const std::string& key,
                  Diagnostics& diag) {
  const std::string problem = k.bound_problem(to_double(n));
  if (problem.empty()) return true;
  diag.add(&n, entry, key, problem, k.unit);
  return false;
}

/// Checks a value's type (and a number's bounds); returns false and reports when wrong.
bool check_value(const Key& k, const toml::node& n, const toml::node* entry, const std::string& key,
                 Diagnostics& diag) {
  switch (k.type) {
    case Type::Float: {
      if (!n.is_number()) {
        diag.add(&n, entry, key, "must be a float", k.unit);
        return false;
      }
      if (!is_finite_number(n)) {
        diag.add(&n, entry, key, "must be finite", k.unit);
        return false;
      }
      return check_bounds(k, n, entry, key, diag);
    }
    case Type::Int:
      if (!n.is_integer()) {
        diag.add(&n, entry, key, "must be an integer", k.unit);
        return false;
      }
      return check_bounds(k, n, entry, key, diag);
    case Type::Bool:
      if (!n.is_boolean()) diag.add(&n, entry, key, "must be true or false");
      return n.is_boolean();
    case Type::String:
      if (!n.is_string()) diag.add(&n, entry, key, "must be a string");
      else if (n.value<std::string>()->empty()) diag.add(&n, entry, key, "must not be empty");
      return n.is_string() && !n.value<std::string>()->empty();
    case Type::Enum: {
      std::string choices;
      for (std::size_t i = 0; i < k.choices.size(); ++i) choices += (i ? ", " : "") + quoted(k.choices[i]);
      const auto s = n.value<std::string>();
      if (!n.is_string() || std::find(k.choices.begin(), k.choices.end(), *s) == k.choices.end()) {
        diag.add(&n, entry, key, "must be one of " + choices);
        return false;
      }
      return true;
    }
    case Type::Vec3:
      if (!is_vec3(n))
        diag.add(&n, entry, key, "must be a vector [x, y, z] of 3 numbers within +-" + number_text(kLargestCount),
                 k.unit);
      return is_vec3(n);
    case Type::Vec3List: {
      const toml::array* a = n.as_array();
      bool ok = a != nullptr;
      if (ok)
        for (auto& e : *a) ok = ok && is_vec3(e);
      if (!ok)
        diag.add(&n, entry, key,
                 "must be a list of points [[x, y, z], ...] of numbers within +-" + number_text(kLargestCount), k.unit);
      return ok;
    }
    case Type::StringList: {
      const toml::array* a = n.as_array();
      bool ok = a != nullptr;
      if (ok)
        for (auto& e : *a) ok = ok && e.is_string();
      if (!ok) diag.add(&n, entry, key, "must be a list of strings [\"a\", \"b\", ...]");
      return ok;
    }
  }
  return false;
}

/// The value a key's `when` condition is decided on: given, else the default; nullopt when
/// that value is itself invalid (already reported).
std::optional<std::string> condition_value(const Schema& sch, const Key& k, const toml::table& entry) {
  const Key* cond = sch.find_key(k.section, k.when_key);
  if (!cond) return std::nullopt;
  if (const toml::node* n = entry.get(k.when_key)) {
    auto s = n->value<std::string>();
    if (!s || std::find(cond->choices.begin(), cond->choices.end(), *s) == cond->choices.end()) return std::nullopt;
    return s;
  }
  if (cond->presence == Presence::Default) return default_node(*cond).value<std::string>();
  return std::nullopt;
}

enum class Applies { Yes, No, Unknown };

Applies applies(const Schema& sch, const Key& k, const toml::table& entry) {
  if (k.when_key.empty()) return Applies::Yes;
  const auto v = condition_value(sch, k, entry);
  if (!v) return Applies::Unknown;
  return std::find(k.when_values.begin(), k.when_values.end(), *v) != k.when_values.end() ? Applies::Yes
                                                                                            : Applies::No;
}

void check_entry(const Schema& sch, const Section& section, const toml::table& entry, const std::string& prefix,
                 Diagnostics& diag) {
  for (auto&& [kk, node] : entry) {
    const std::string name(kk.str());
    const std::string key = prefix + key_text(name);
    const Key* k = sch.find_key(section.name, name);
    if (!k) {
      diag.add(&node, &entry, key, "unknown key" + suggestion(name, key_names(sch, section.name), prefix));
      continue;
    }
    if (!check_value(*k, node, &entry, key, diag)) continue;
    if (applies(sch, *k, entry) == Applies::No) {
      const auto v = condition_value(sch, *k, entry);
      std::string only;
      for (std::size_t i = 0; i < k->when_values.size(); ++i) only += (i ? " or " : "") + quoted(k->when_values[i]);
      diag.add(&node, &entry, key,
               "does not apply to " + k->when_key + " = " + quoted(*v) + " (only to " + k->when_key + " = " + only + ")");
    }
  }
  for (const Key* k : sch.section_keys(section.name)) {
    if (k->presence != Presence::Required || entry.get(k->name)) continue;
    if (applies(sch, *k, entry) != Applies::Yes) continue;
    diag.add(nullptr, &entry, prefix + k->name,
             "required key is missing" + (k->when_key.empty() ? std::string()
                                                              : " (" + k->when_key + " = " +
                                                                    quoted(*condition_value(sch, *k, entry)) + ")"),
             k->unit);
  }
}

/// Every entry of the scene: its section, its table and its key prefix.
struct Entry {
  const Section* section;
  toml::table* table;
  std::string prefix;  // "contact.", "materials.steel.", "particles[2]."
  std::string name;    // the NAME of a NamedTables entry
  std::size_t index;   // position of an ArrayOfTables entry in its array
};

std::vector<Entry> validate_structure(const Schema& sch, toml::table& root, Diagnostics& diag) {
  std::vector<Entry> entries;
  for (auto&& [kk, node] : root) {
    const std::string name(kk.str());
    const Section* s = sch.find_section(name);
    if (!s) {
      const std::string what = node.is_table() || node.is_array_of_tables() ? "unknown section" : "unknown key";
      diag.add_value(&node, &root, key_text(name),
                     node.is_table() ? "(table)" : node.is_array_of_tables() ? "(array of tables)" : value_text(node),
               what + suggestion(name, section_names(sch), ""));
      continue;
    }
    switch (s->layout) {
      case Layout::Table:
        if (!node.is_table()) {
          diag.add(&node, &root, name, "must be a table [" + name + "]");
          continue;
        }
        entries.push_back({s, node.as_table(), name + ".", "", 0});
        break;
      case Layout::NamedTables:
        if (!node.is_table()) {
          diag.add(&node, &root, name, "must be tables [" + name + ".NAME]");
          continue;
        }
        for (auto&& [ek, en] : *node.as_table()) {
          const std::string ename(ek.str());
          const std::string key = name + "." + key_text(ename);
          if (!en.is_table()) {
            diag.add(&en, node.as_table(), key, "must be a table [" + key + "]");
            continue;
          }
          entries.push_back({s, en.as_table(), key + ".", ename, 0});
        }
        break;
      case Layout::ArrayOfTables: {
        toml::array* a = node.as_array();
        if (!a || !std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_table(); })) {
          diag.add(&node, &root, name, "must be an array of tables [[" + name + "]]");
          continue;
        }
        for (std::size_t i = 0; i < a->size(); ++i)
          entries.push_back({s, a->get(i)->as_table(), name + "[" + std::to_string(i) + "].", "", i});
        break;
      }
    }
  }
  for (const Entry& e : entries) check_entry(sch, *e.section, *e.table, e.prefix, diag);
  return entries;
}

// ---------------------------------------------------------------- defaults

/// The value of a Derived key that is absent, or nullopt when it cannot be derived (reported
/// by the checks).
std::optional<std::string> derived_text(const Key& k, const Entry& e, const toml::table& root) {
  switch (k.derivation) {
    case Derivation::CopyOf:
      return std::nullopt;
    case Derivation::IndexedName:
      return k.derivation_arg + std::to_string(e.index);
    case Derivation::OnlyEntryOf: {
      const toml::table* t = root.get_as<toml::table>(k.derivation_arg);
      if (!t || t->size() != 1) return std::nullopt;
      return std::string(t->begin()->first.str());
    }
  }
  return std::nullopt;
}

void fill_defaults(const Schema& sch, toml::table& root, std::vector<Entry>& entries) {
  // Sections that exist with their defaults alone.
  for (const Section& s : sch.sections()) {
    if (s.layout != Layout::Table || !s.defaults_when_absent || root.get(s.name)) continue;
    root.insert_or_assign(s.name, toml::table{});
    entries.push_back({&s, root.get(s.name)->as_table(), s.name + ".", "", 0});
  }
  for (Entry& e : entries) {
    toml::table& t = *e.table;
    for (const Key* k : sch.section_keys(e.section->name)) {
      if (t.get(k->name)) continue;
      if (applies(sch, *k, t) != Applies::Yes) continue;
      if (k->presence == Presence::Default) {
        default_node(*k).visit([&](auto&& v) { t.insert_or_assign(k->name, v); });
      } else if (k->presence == Presence::Derived && k->derivation == Derivation::CopyOf) {
        if (const toml::node* other = t.get(k->derivation_arg)) other->visit([&](auto&& v) { t.insert_or_assign(k->name, v); });
      } else if (k->presence == Presence::Derived) {
        if (const auto v = derived_text(*k, e, root)) t.insert_or_assign(k->name, *v);
      }
    }
  }
}

/// Floats given as integers are stored as floats, so the resolved scene shows their type.
/// (After the checks: a replaced node loses its place in the file.)
void store_floats_as_floats(const Schema& sch, std::vector<Entry>& entries) {
  auto to_float = [](toml::array& a) {
    for (std::size_t j = 0; j < a.size(); ++j)
      if (a.get(j)->is_integer()) a.replace(a.cbegin() + static_cast<std::ptrdiff_t>(j), to_double(*a.get(j)));
  };
  for (Entry& e : entries)
    for (const Key* k : sch.section_keys(e.section->name)) {
      toml::node* n = e.table->get(k->name);
      if (!n) continue;
      if (k->type == Type::Float && n->is_integer()) e.table->insert_or_assign(k->name, to_double(*n));
      if (k->type == Type::Vec3) to_float(*n->as_array());
      if (k->type == Type::Vec3List)
        for (auto& p : *n->as_array()) to_float(*p.as_array());
    }
}

// ---------------------------------------------------------------- checks of the scene layer's sections

struct Checker {
  const Schema& sch;
  Diagnostics& diag;
  const toml::table& root;

  std::vector<std::pair<std::string, const toml::table*>> named(const char* section) const {
    std::vector<std::pair<std::string, const toml::table*>> out;
    if (auto* t = root.get_as<toml::table>(section))
      for (auto&& [k, v] : *t) out.emplace_back(std::string(k.str()), v.as_table());
    return out;
  }
  std::vector<const toml::table*> listed(const std::string& section) const {
    std::vector<const toml::table*> out;
    if (auto* a = root.get_as<toml::array>(section))
      for (auto& e : *a) out.push_back(e.as_table());
    return out;
  }

  static std::string names_list(const std::vector<std::string>& names) {
    if (names.empty()) return "none";
    std::string s;
    for (std::size_t i = 0; i < names.size() && i < 8; ++i) s += (i ? ", " : "") + names[i];
    return s + (names.size() > 8 ? ", ..." : "");
  }

  void reference(const toml::table& entry, const std::string& key, const char* field, const char* what,
                 const std::vector<std::string>& names) {
    const toml::node* n = entry.get(field);
    if (!n) return;
    const std::string v = *n->value<std::string>();
    if (std::find(names.begin(), names.end(), v) == names.end()) diag.add(n, &entry, key, unknown_name_text(what, v, names));
  }

  /// Names of an array section: unique; returns them in order.
  std::vector<std::string> unique_names(const std::string& section) {
    std::vector<std::string> names;
    std::map<std::string, std::size_t> first;
    const auto entries = listed(section);
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const toml::node* n = entries[i]->get("name");
      if (!n) continue;
      const std::string v = *n->value<std::string>();
      const std::string key = section + "[" + std::to_string(i) + "].name";
      if (first.count(v)) {
        const std::string what = section.substr(0, section.size() - 1);  // "particles" -> "particle"
        diag.add(n, entries[i], key, "duplicate " + what + " name (also " + section + "[" + std::to_string(first[v]) + "])");
      } else {
        first[v] = i;
      }
      names.push_back(v);
    }
    return names;
  }

  void check_shapes(const std::vector<std::string>& materials) {
    for (auto& [name, t] : named("shapes")) {
      const std::string p = "shapes." + key_text(name) + ".";
      if (!t->get("material")) {
        diag.add(nullptr, t, p + "material",
                 materials.empty() ? "the scene defines no [materials.NAME]"
                                   : "required when the scene defines more than one material (" +
                                         names_list(materials) + ")");
      }
      reference(*t, p + "material", "material", "material", materials);
      const double d = to_double(*t->get("sphere_diameter"));
      const toml::node* s = t->get("spacing");
      if (to_double(*s) > d)
        diag.add(s, t, p + "spacing", "sphere spacing s must not exceed sphere_diameter d = " + float_text(d), "m");
      const ShapeKind* kind = find_shape_kind(*t->get("kind")->value<std::string>());
      if (!kind || !kind->check) continue;
      for (const auto& [key, what] : kind->check(values_of(sch, "shapes", *t, p))) {
        const std::string field = key.substr(0, key.find('['));
        const toml::node* at = t->get(field);
        if (const toml::array* a = at ? at->as_array() : nullptr; a && key.size() > field.size()) {
          const std::size_t index = std::stoul(key.substr(field.size() + 1));
          if (index < a->size()) {
            diag.add(a->get(index), at, p + key, what, sch.key("shapes", field).unit);
            continue;
          }
        }
        diag.add(at, t, p + key, what, sch.key("shapes", field).unit);
      }
    }
  }

  void check_groups(const std::vector<std::string>& particle_names) {
    const auto groups = listed("groups");
    for (std::size_t i = 0; i < groups.size(); ++i) {
      const toml::table& g = *groups[i];
      const std::string p = "groups[" + std::to_string(i) + "].";
      if (const toml::node* list = g.get("particles")) {
        if (list->as_array()->empty())
          diag.add(list, &g, p + "particles",
                   "an empty list selects no particle: leave the key out to select every particle");
        for (auto& e : *list->as_array()) {
          const std::string v = *e.value<std::string>();
          if (std::find(particle_names.begin(), particle_names.end(), v) == particle_names.end())
            diag.add(&e, list, p + "particles", unknown_name_text("particle", v, particle_names));
        }
      }
      const toml::node* lo = g.get("box_min");
      const toml::node* hi = g.get("box_max");
      if (!lo != !hi) {
        diag.add(lo ? lo : hi, &g, p + (lo ? "box_min" : "box_max"),
                 std::string("given without ") + (lo ? "box_max" : "box_min") + "; a box needs both corners", "m");
      } else if (lo && (to_vec3(*lo).array() > to_vec3(*hi).array()).any()) {
        diag.add(hi, &g, p + "box_max", "every component must be >= box_min = " + value_text(*lo), "m");
      }
    }
  }

  void run() {
    std::vector<std::string> materials, shapes;
    for (auto& [name, t] : named("materials")) materials.push_back(name);
    for (auto& [name, t] : named("shapes")) shapes.push_back(name);
    check_shapes(materials);
    // Every array section with names has unique names.
    std::map<std::string, std::vector<std::string>> names;
    for (const Section& s : sch.sections())
      if (s.layout == Layout::ArrayOfTables && sch.find_key(s.name, "name")) names[s.name] = unique_names(s.name);
    const auto particles = listed("particles");
    for (std::size_t i = 0; i < particles.size(); ++i)
      reference(*particles[i], "particles[" + std::to_string(i) + "].shape", "shape", "shape", shapes);
    check_groups(names["particles"]);
  }

  /// The entry's values (validated, defaults filled) as a ValueTable.
  static ValueTable values_of(const Schema& sch, const std::string& section, const toml::table& t,
                              const std::string& prefix);
};

// ---------------------------------------------------------------- SceneSpec

/// One validated value as the schema types it.
SceneValue scene_value(const Key& k, const toml::node& n) {
  switch (k.type) {
    case Type::Float: return to_double(n);
    case Type::Int: return n.as_integer()->get();
    case Type::Bool: return *n.value<bool>();
    case Type::String:
    case Type::Enum: return *n.value<std::string>();
    case Type::Vec3: return to_vec3(n);
    case Type::Vec3List: {
      std::vector<Vec3> points;
      for (auto& p : *n.as_array()) points.push_back(to_vec3(p));
      return points;
    }
    case Type::StringList: {
      std::vector<std::string> list;
      for (auto& e : *n.as_array()) list.push_back(*e.value<std::string>());
      return list;
    }
  }
  return 0.0;
}

ValueTable Checker::values_of(const Schema& sch, const std::string& section, const toml::table& t,
                              const std::string& prefix) {
  ValueTable v(prefix, t.source().begin.line);
  for (const Key* k : sch.section_keys(section))
    if (const toml::node* n = t.get(k->name)) v.set(k->name, scene_value(*k, *n));
  return v;
}

/// The places of every section, entry, key and list element of the scene as given.
void record_places(const toml::node& n, const std::string& key, const Diagnostics& diag,
                   std::map<std::string, KeyPlace>& places) {
  KeyPlace p;
  p.line = n.source().begin.line;
  p.column = n.source().begin.column;
  p.from_set = diag.from_set(&n);
  p.value = n.is_table() ? "(table)" : n.is_array_of_tables() ? "(array of tables)" : value_text(n);
  places.emplace(key, p);
  if (const toml::table* t = n.as_table()) {
    for (auto&& [k, v] : *t) record_places(v, key.empty() ? key_text(k.str()) : key + "." + key_text(k.str()), diag, places);
  } else if (const toml::array* a = n.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) record_places(*a->get(i), key + "[" + std::to_string(i) + "]", diag, places);
  }
}

ShapeSpec shape_spec(const std::string& name, const ValueTable& t) {
  ShapeSpec s;
  s.name = name;
  s.kind = t.text("kind");
  s.values = t;
  s.sphere_diameter = t.number("sphere_diameter");
  s.spacing = t.number("spacing");
  if (t.text("section") == "circle") {
    s.section.kind = SectionSpec::Kind::Circle;
    s.section.diameter = t.number("wire_diameter");
  } else {
    s.section.kind = SectionSpec::Kind::Rectangle;
    s.section.width = t.number("wire_width");
    s.section.thickness = t.number("wire_thickness");
  }
  s.material = t.text("material");
  s.yield_stress = t.number("yield_stress");
  return s;
}

GroupSpec group_spec(const ValueTable& t) {
  GroupSpec g;
  g.name = t.text("name");
  if (t.has("particles")) g.particles = t.strings("particles");
  if (t.has("box_min")) g.box_min = t.vec("box_min");
  if (t.has("box_max")) g.box_max = t.vec("box_max");
  g.motion = t.text("motion") == "velocity" ? GroupSpec::Motion::Velocity : GroupSpec::Motion::Clamp;
  if (g.motion == GroupSpec::Motion::Velocity) {
    g.velocity = t.vec("velocity");
    g.ramp_time = t.number("ramp_time");
  }
  g.key = t.key("name");
  return g;
}

/// The typed sections of the scene layer, and every entry as a ValueTable.
SceneSpec to_spec(const Schema& sch, const std::vector<Entry>& entries, const std::string& source) {
  SceneSpec spec;
  spec.source = source;
  for (const Entry& e : entries) {
    const std::string& section = e.section->name;
    ValueTable t = Checker::values_of(sch, section, *e.table, e.prefix);
    if (section == "materials") {
      MaterialSpec& m = spec.materials[e.name];
      m.name = e.name;
      m.young_modulus = t.number("young_modulus");
      m.poisson_ratio = t.number("poisson_ratio");
      m.density = t.number("density");
    } else if (section == "shapes") {
      spec.shapes[e.name] = shape_spec(e.name, t);
    } else if (section == "particles") {
      PlacementSpec p;
      p.name = t.text("name");
      p.shape = t.text("shape");
      p.position = t.vec("position");
      p.rotation_deg = t.vec("rotation");
      p.key = e.prefix.substr(0, e.prefix.size() - 1);
      spec.particles.push_back(p);
    } else if (section == "groups") {
      spec.groups.push_back(group_spec(t));
    }
    spec.sections[section].push_back(std::move(t));
  }
  spec.name = spec.table("scene")->text("name");
  const ValueTable& o = *spec.table("output");
  spec.output.directory = o.text("directory");
  spec.output.vtk = o.flag("vtk");
  spec.output.plots = o.flag("plots");
  spec.output.snapshots = static_cast<int>(o.integer("snapshots"));
  return spec;
}

/// The resolved scene as TOML, sections and keys in schema order.
std::string resolved_text(const Schema& sch, const toml::table& root, const std::string& source) {
  std::ostringstream out;
  out << "# Resolved scene (every default filled in) from " << source << "\n";
  auto write_entry = [&](const Section& s, const toml::table& t) {
    for (const Key* k : sch.section_keys(s.name))
      if (const toml::node* n = t.get(k->name)) out << k->name << " = " << value_text(*n) << "\n";
  };
  for (const Section& s : sch.sections()) {
    const toml::node* node = root.get(s.name);
    if (!node) continue;
    switch (s.layout) {
      case Layout::Table:
        out << "\n[" << s.name << "]\n";
        write_entry(s, *node->as_table());
        break;
      case Layout::NamedTables:
        for (auto&& [k, v] : *node->as_table()) {
          out << "\n[" << s.name << "." << key_text(k.str()) << "]\n";
          write_entry(s, *v.as_table());
        }
        break;
      case Layout::ArrayOfTables:
        for (auto& e : *node->as_array()) {
          out << "\n[[" << s.name << "]]\n";
          write_entry(s, *e.as_table());
        }
        break;
    }
  }
  return out.str();
}

}  // namespace

SceneSpec parse_scene_text(const std::string& text, const std::string& source_name, const Schema& sch,
                           const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    throw InputError(source_name + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": malformed TOML: " + std::string(e.description()));
  }
  Diagnostics diag(source_name);
  for (const std::string& o : overrides) apply_override(sch, root, o, diag);
  std::map<std::string, KeyPlace> places;
  for (auto&& [k, v] : root) record_places(v, key_text(k.str()), diag, places);

  std::vector<Entry> entries = validate_structure(sch, root, diag);
  diag.throw_if_any();
  fill_defaults(sch, root, entries);
  Checker{sch, diag, root}.run();
  diag.throw_if_any();
  store_floats_as_floats(sch, entries);

  SceneSpec spec = to_spec(sch, entries, source_name);
  spec.places = std::move(places);
  spec.resolved_toml = resolved_text(sch, root, source_name);
  return spec;
}

SceneSpec parse_scene_file(const std::string& path, const Schema& sch, const std::vector<std::string>& overrides) {
  struct stat status {};
  if (stat(path.c_str(), &status) != 0) throw InputError(path + ": cannot read the scene file");
  if (!S_ISREG(status.st_mode))
    throw InputError(path + ": the scene is not a regular file" + (S_ISDIR(status.st_mode) ? " (a directory)" : ""));
  if (static_cast<std::uintmax_t>(status.st_size) > kLargestSceneFile)
    throw InputError(path + ": the scene file is larger than " + std::to_string(kLargestSceneFile >> 20) +
                     " MiB; a scene is a description, not data");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_text(text.str(), path, sch, overrides);
}

}  // namespace tangle
