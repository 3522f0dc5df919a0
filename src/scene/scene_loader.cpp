// Scene loading: parse (toml++), apply --set overrides, validate against the schema, fill
// defaults, check cross references and physical sense, then fill SceneSpec and its resolved TOML.
#include "src/scene/scene_loader.hpp"

#include "src/core/pair_layout.hpp"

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

#include <toml++/toml.h>

#include "src/core/errors.hpp"
#include "src/scene/schema.hpp"

namespace tangle {
namespace {

using schema::Key;
using schema::Layout;
using schema::Presence;
using schema::Section;
using schema::Type;

// ---------------------------------------------------------------- value text

/// The shortest text that reads back as exactly v, as a TOML float: fixed notation for
/// 1e-4 <= |v| < 1e6, else d.ddde<exp>.
std::string float_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0) return std::signbit(v) ? "-0.0" : "0.0";
  char buf[64];
  int digits = 1;
  for (; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  const std::string sci = buf;
  const std::size_t e = sci.find('e');
  const int exponent = std::stoi(sci.substr(e + 1));
  std::string s;
  if (exponent >= -4 && exponent < 6) {
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, digits - 1 - exponent), v);
    s = buf;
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

std::string bound_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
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

struct Issue {
  bool from_set = false;
  std::uint32_t line = 0, column = 0;
  std::string text;
};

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

  /// A problem with `node` (or, when it has no place in the file, with `fallback`).
  void add_value(const toml::node* node, const toml::node* fallback, const std::string& key,
                 const std::string& value, const std::string& what, const std::string& unit = "") {
    Issue is;
    auto from_set = [&](const toml::node* n) { return n && overrides_.count(n); };
    auto placed = [&](const toml::node* n) { return n && !overrides_.count(n) && n->source().begin.line > 0; };
    const toml::node* at = nullptr;
    if (from_set(node) || (!placed(node) && from_set(fallback))) {
      is.from_set = true;
    } else {
      at = placed(node) ? node : placed(fallback) ? fallback : nullptr;
      is.line = at ? at->source().begin.line : 1;
      is.column = at ? at->source().begin.column : 1;
    }
    std::string where = is.from_set ? std::string("--set")
                                    : source_ + ":" + std::to_string(is.line) + ":" + std::to_string(is.column);
    is.text = where + ": key '" + key + "' = " + value + ": " + what + (unit.empty() ? "" : " [" + unit + "]");
    issues_.push_back(std::move(is));
  }

  void add(const toml::node* node, const toml::node* fallback, const std::string& key, const std::string& what,
           const std::string& unit = "") {
    add_value(node, fallback, key, node ? value_text(*node) : "(missing)", what, unit);
  }

  bool empty() const { return issues_.empty(); }

  void throw_if_any() {
    if (issues_.empty()) return;
    std::stable_sort(issues_.begin(), issues_.end(), [](const Issue& a, const Issue& b) {
      if (a.from_set != b.from_set) return a.from_set;
      return std::tie(a.line, a.column) < std::tie(b.line, b.column);
    });
    constexpr std::size_t kMax = 25;
    std::string msg;
    for (std::size_t i = 0; i < issues_.size() && i < kMax; ++i) msg += (i ? "\n" : "") + issues_[i].text;
    if (issues_.size() > kMax) msg += "\n... and " + std::to_string(issues_.size() - kMax) + " more problems";
    throw InputError(msg);
  }

 private:
  std::string source_;
  std::vector<Issue> issues_;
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
      if (!std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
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

std::vector<std::string> section_names() {
  std::vector<std::string> out;
  for (const Section& s : schema::sections()) out.push_back(s.name);
  return out;
}

std::vector<std::string> key_names(const std::string& section) {
  std::vector<std::string> out;
  for (const Key* k : schema::section_keys(section)) out.push_back(k->name);
  return out;
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates, const std::string& prefix) {
  const std::string c = schema::closest(word, candidates);
  return c.empty() ? "" : " (did you mean '" + prefix + c + "'?)";
}

[[noreturn]] void bad_override(const std::string& key, const std::string& value, const std::string& what) {
  throw InputError("--set: key '" + key + "' = " + value + ": " + what);
}

/// Applies one `KEY=VALUE` override to the parsed scene.
void apply_override(toml::table& root, const std::string& text, Diagnostics& diag) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError("--set: '" + text + "' is not KEY=VALUE (e.g. --set contact.friction=0.5)");
  const std::string key = trim(text.substr(0, eq)), raw = trim(text.substr(eq + 1));
  const std::string shown = raw.empty() ? "(empty)" : raw;

  std::vector<PathPart> parts;
  if (!split_path(key, parts) || parts[0].name.empty())
    bad_override(key, shown, "not a key path (e.g. shapes.staple.theta or particles[0].position)");
  const Section* section = schema::find_section(parts[0].name);
  if (!section) bad_override(key, shown, "unknown section" + suggestion(parts[0].name, section_names(), ""));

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
  if (!schema::find_key(section->name, leaf)) {
    std::string prefix = key.substr(0, key.size() - leaf.size());
    bad_override(key, shown, "unknown key" + suggestion(leaf, key_names(section->name), prefix));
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

bool is_vec3(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) return false;
  for (auto& e : *a)
    if (!is_finite_number(e)) return false;
  return true;
}

Vec3 to_vec3(const toml::node& n) {
  const toml::array& a = *n.as_array();
  return {a.get(0)->value<double>().value(), a.get(1)->value<double>().value(), a.get(2)->value<double>().value()};
}

double to_double(const toml::node& n) { return n.value<double>().value(); }

const toml::node& default_node(const Key& k) {
  static std::map<const Key*, toml::table> cache;
  auto it = cache.find(&k);
  if (it == cache.end()) it = cache.emplace(&k, toml::parse(std::string_view("v = " + k.default_toml))).first;
  return *it->second.get("v");
}

/// Checks a number against the key's bounds; returns false and reports when outside.
bool check_bounds(const Key& k, const toml::node& n, const toml::node* entry, const std::string& key,
                  Diagnostics& diag) {
  const double v = to_double(n);
  const bool lo = !k.min || (k.min->closed ? v >= k.min->value : v > k.min->value);
  const bool hi = !k.max || (k.max->closed ? v <= k.max->value : v < k.max->value);
  if (lo && hi) return true;
  std::string what;
  if (k.min && k.max)
    what = "must be in " + k.bounds_text();
  else if (k.min)
    what = std::string("must be ") + (k.min->closed ? ">= " : "> ") + bound_text(k.min->value);
  else
    what = std::string("must be ") + (k.max->closed ? "<= " : "< ") + bound_text(k.max->value);
  diag.add(&n, entry, key, what, k.unit);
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
      return n.is_string();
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
      if (!is_vec3(n)) diag.add(&n, entry, key, "must be a vector [x, y, z] of 3 finite numbers", k.unit);
      return is_vec3(n);
    case Type::Vec3List: {
      const toml::array* a = n.as_array();
      bool ok = a != nullptr;
      if (ok)
        for (auto& e : *a) ok = ok && is_vec3(e);
      if (!ok) diag.add(&n, entry, key, "must be a list of points [[x, y, z], ...] of finite numbers", k.unit);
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
std::optional<std::string> condition_value(const Key& k, const toml::table& entry) {
  const Key* cond = schema::find_key(k.section, k.when_key);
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

Applies applies(const Key& k, const toml::table& entry) {
  if (k.when_key.empty()) return Applies::Yes;
  const auto v = condition_value(k, entry);
  if (!v) return Applies::Unknown;
  return std::find(k.when_values.begin(), k.when_values.end(), *v) != k.when_values.end() ? Applies::Yes
                                                                                            : Applies::No;
}

void check_entry(const Section& section, const toml::table& entry, const std::string& prefix, Diagnostics& diag) {
  for (auto&& [kk, node] : entry) {
    const std::string name(kk.str());
    const std::string key = prefix + key_text(name);
    const Key* k = schema::find_key(section.name, name);
    if (!k) {
      diag.add(&node, &entry, key, "unknown key" + suggestion(name, key_names(section.name), prefix));
      continue;
    }
    if (!check_value(*k, node, &entry, key, diag)) continue;
    if (applies(*k, entry) == Applies::No) {
      const auto v = condition_value(*k, entry);
      std::string only;
      for (std::size_t i = 0; i < k->when_values.size(); ++i) only += (i ? " or " : "") + quoted(k->when_values[i]);
      diag.add(&node, &entry, key,
               "does not apply to " + k->when_key + " = " + quoted(*v) + " (only to " + k->when_key + " = " + only + ")");
    }
  }
  for (const Key* k : schema::section_keys(section.name)) {
    if (k->presence != Presence::Required || entry.get(k->name)) continue;
    if (applies(*k, entry) != Applies::Yes) continue;
    diag.add(nullptr, &entry, prefix + k->name,
             "required key is missing" + (k->when_key.empty() ? std::string()
                                                              : " (" + k->when_key + " = " +
                                                                    quoted(*condition_value(*k, entry)) + ")"),
             k->unit);
  }
}

/// Every entry of the scene: its section, its table and its key prefix.
struct Entry {
  const Section* section;
  toml::table* table;
  std::string prefix;  // "contact.", "materials.steel.", "particles[2]."
  std::string name;    // the NAME of a NamedTables entry
};

std::vector<Entry> validate_structure(toml::table& root, Diagnostics& diag) {
  std::vector<Entry> entries;
  for (auto&& [kk, node] : root) {
    const std::string name(kk.str());
    const Section* s = schema::find_section(name);
    if (!s) {
      const std::string what = node.is_table() || node.is_array_of_tables() ? "unknown section" : "unknown key";
      diag.add_value(&node, &root, key_text(name),
                     node.is_table() ? "(table)" : node.is_array_of_tables() ? "(array of tables)" : value_text(node),
               what + suggestion(name, section_names(), ""));
      continue;
    }
    switch (s->layout) {
      case Layout::Table:
        if (!node.is_table()) {
          diag.add(&node, &root, name, "must be a table [" + name + "]");
          continue;
        }
        entries.push_back({s, node.as_table(), name + ".", ""});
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
          entries.push_back({s, en.as_table(), key + ".", ename});
        }
        break;
      case Layout::ArrayOfTables: {
        toml::array* a = node.as_array();
        if (!a || !std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_table(); })) {
          diag.add(&node, &root, name, "must be an array of tables [[" + name + "]]");
          continue;
        }
        for (std::size_t i = 0; i < a->size(); ++i)
          entries.push_back({s, a->get(i)->as_table(), name + "[" + std::to_string(i) + "].", ""});
        break;
      }
    }
  }
  for (const Entry& e : entries) check_entry(*e.section, *e.table, e.prefix, diag);
  return entries;
}

// ---------------------------------------------------------------- defaults

void fill_defaults(toml::table& root, std::vector<Entry>& entries) {
  // Sections that exist with their defaults alone.
  for (const Section& s : schema::sections()) {
    if (s.layout != Layout::Table || !s.defaults_when_absent || root.get(s.name)) continue;
    root.insert_or_assign(s.name, toml::table{});
    entries.push_back({&s, root.get(s.name)->as_table(), s.name + ".", ""});
  }
  std::size_t materials = 0;
  std::string only_material;
  for (const Entry& e : entries)
    if (e.section->name == "materials") ++materials, only_material = e.name;

  std::map<std::string, std::size_t> index;  // position of the entry in its array section
  for (Entry& e : entries) {
    toml::table& t = *e.table;
    const std::size_t i = e.section->layout == Layout::ArrayOfTables ? index[e.section->name]++ : 0;
    for (const Key* k : schema::section_keys(e.section->name)) {
      if (t.get(k->name)) continue;
      if (applies(*k, t) != Applies::Yes) continue;
      if (k->presence == Presence::Default) {
        default_node(*k).visit([&](auto&& v) { t.insert_or_assign(k->name, v); });
      } else if (k->presence == Presence::Derived) {
        const std::string& sec = e.section->name;
        if (k->name == "name" && sec == "particles") t.insert_or_assign("name", "p" + std::to_string(i));
        if (k->name == "name" && sec == "walls") t.insert_or_assign("name", "wall" + std::to_string(i));
        if (k->name == "name" && sec == "rods") t.insert_or_assign("name", "rod" + std::to_string(i));
        if (k->name == "material" && materials == 1) t.insert_or_assign("material", only_material);
        if (k->name == "spacing") t.insert_or_assign("spacing", to_double(*t.get("sphere_diameter")));
      }
    }
  }
}

/// Floats given as integers are stored as floats, so the resolved scene shows their type.
/// (After the checks: a replaced node loses its place in the file.)
void store_floats_as_floats(std::vector<Entry>& entries) {
  auto to_float = [](toml::array& a) {
    for (std::size_t j = 0; j < a.size(); ++j)
      if (a.get(j)->is_integer()) a.replace(a.cbegin() + static_cast<std::ptrdiff_t>(j), to_double(*a.get(j)));
  };
  for (Entry& e : entries)
    for (const Key* k : schema::section_keys(e.section->name)) {
      toml::node* n = e.table->get(k->name);
      if (!n) continue;
      if (k->type == Type::Float && n->is_integer()) e.table->insert_or_assign(k->name, to_double(*n));
      if (k->type == Type::Vec3) to_float(*n->as_array());
      if (k->type == Type::Vec3List)
        for (auto& p : *n->as_array()) to_float(*p.as_array());
    }
}

// ---------------------------------------------------------------- scene checks

struct Checker {
  Diagnostics& diag;
  const toml::table& root;

  std::vector<std::pair<std::string, const toml::table*>> named(const char* section) const {
    std::vector<std::pair<std::string, const toml::table*>> out;
    if (auto* t = root.get_as<toml::table>(section))
      for (auto&& [k, v] : *t) out.emplace_back(std::string(k.str()), v.as_table());
    return out;
  }
  std::vector<const toml::table*> listed(const char* section) const {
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
    if (std::find(names.begin(), names.end(), v) == names.end()) {
      const std::string near = schema::closest(v, names);
      diag.add(n, &entry, key, std::string("no ") + what + " named " + quoted(v) +
                                   (near.empty() ? "" : " (did you mean " + quoted(near) + "?)") + ", defined: " +
                                   names_list(names));
    }
  }

  /// Names of an array section: unique; returns them in order.
  std::vector<std::string> unique_names(const char* section, const char* what) {
    std::vector<std::string> names;
    std::map<std::string, std::size_t> first;
    const auto entries = listed(section);
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const toml::node* n = entries[i]->get("name");
      if (!n) continue;
      const std::string v = *n->value<std::string>();
      const std::string key = std::string(section) + "[" + std::to_string(i) + "].name";
      if (first.count(v)) {
        diag.add(n, entries[i], key, std::string("duplicate ") + what + " name (also " + section + "[" +
                                         std::to_string(first[v]) + "])");
      } else {
        first[v] = i;
      }
      names.push_back(v);
    }
    return names;
  }

  void run() {
    std::vector<std::string> materials, shapes;
    for (auto& [name, t] : named("materials")) materials.push_back(name);
    for (auto& [name, t] : named("shapes")) shapes.push_back(name);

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
      if (const toml::node* pts = t->get("points")) {
        const toml::array& a = *pts->as_array();
        if (a.size() < 2) diag.add(pts, t, p + "points", "a polyline needs at least 2 points", "m");
        for (std::size_t i = 1; i < a.size(); ++i)
          if ((to_vec3(*a.get(i)) - to_vec3(*a.get(i - 1))).norm() == 0)
            diag.add(a.get(i), pts, p + "points[" + std::to_string(i) + "]",
                     "zero-length segment (point " + std::to_string(i) + " equals point " + std::to_string(i - 1) + ")",
                     "m");
      }
    }

    const auto particles = listed("particles");
    const toml::table* pair = root.get_as<toml::table>("pair_test");
    if (pair) {
      if (!particles.empty())
        diag.add(particles.front(), &root, "particles", "[pair_test] places its own particles: remove [[particles]]");
      if (!listed("groups").empty())
        diag.add(listed("groups").front(), &root, "groups", "[pair_test] makes its own groups: remove [[groups]]");
      reference(*pair, "pair_test.shape", "shape", "shape", shapes);
      const toml::node* s = pair->get("shape");
      const toml::table* all_shapes = root.get_as<toml::table>("shapes");
      const toml::table* shape = all_shapes ? all_shapes->get_as<toml::table>(*s->value<std::string>()) : nullptr;
      if (shape && *shape->get("kind")->value<std::string>() != "staple")
        diag.add(s, pair, "pair_test.shape", "the pair test needs a shape of kind \"staple\"");
    } else {
      if (particles.empty()) diag.add(nullptr, &root, "particles", "the scene places no [[particles]]");
    }
    if (const toml::table* sv = root.get_as<toml::table>("solver");
        sv && sv->get("kind") && *sv->get("kind")->value<std::string>() == "quasistatic") {
      if (!pair)
        diag.add(sv->get("kind"), sv, "solver.kind",
                 "the quasi-static path runs a protocol: the scene needs a [pair_test] section");
      const double inc = to_double(*sv->get("increment"));
      if (to_double(*sv->get("min_increment")) > inc)
        diag.add(sv->get("min_increment"), sv, "solver.min_increment",
                 "must not exceed solver.increment = " + float_text(inc), "-");
      if (to_double(*sv->get("max_increment")) < inc)
        diag.add(sv->get("max_increment"), sv, "solver.max_increment",
                 "must not be below solver.increment = " + float_text(inc), "-");
    }
    const std::vector<std::string> particle_names = unique_names("particles", "particle");
    for (std::size_t i = 0; i < particles.size(); ++i)
      reference(*particles[i], "particles[" + std::to_string(i) + "].shape", "shape", "shape", shapes);

    unique_names("groups", "group");
    const auto groups = listed("groups");
    for (std::size_t i = 0; i < groups.size(); ++i) {
      const toml::table& g = *groups[i];
      const std::string p = "groups[" + std::to_string(i) + "].";
      if (const toml::node* list = g.get("particles"))
        for (auto& e : *list->as_array()) {
          const std::string v = *e.value<std::string>();
          if (std::find(particle_names.begin(), particle_names.end(), v) == particle_names.end())
            diag.add(&e, list, p + "particles",
                     "no particle named " + quoted(v) + ", defined: " + names_list(particle_names));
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

    unique_names("walls", "wall");
    const auto walls = listed("walls");
    for (std::size_t i = 0; i < walls.size(); ++i) {
      const toml::node* n = walls[i]->get("normal");
      if (n && to_vec3(*n).norm() == 0)
        diag.add(n, walls[i], "walls[" + std::to_string(i) + "].normal", "the wall normal must not be zero", "-");
    }
    unique_names("rods", "rod");
  }
};

// ---------------------------------------------------------------- SceneSpec

std::string str(const toml::table& t, const char* k) { return *t.get(k)->value<std::string>(); }
double num(const toml::table& t, const char* k) { return to_double(*t.get(k)); }
Vec3 vec(const toml::table& t, const char* k) { return to_vec3(*t.get(k)); }
bool flag(const toml::table& t, const char* k) { return *t.get(k)->value<bool>(); }

/// The pair protocol's particles and groups: A, B, C fully latched (DESIGN 4.1); clamp_A
/// (far leg and far half crown of A, x < x_A) moves to -x, clamp_C (x > x_C) to +x.
void place_pair_test(SceneSpec& spec, std::size_t line) {
  const PairTestSpec& p = *spec.pair_test;
  const ShapeSpec& shape = spec.shapes.at(p.shape);
  PairLayout layout;
  try {
    layout = fully_latched_layout(shape, p.gap_fraction);
  } catch (const InputError& e) {
    throw InputError(spec.source + ":" + std::to_string(line) + ": key 'pair_test.shape' = \"" + p.shape +
                     "\": " + e.what());
  }
  const Vec3 rotations[3] = {layout.rotation_A_deg, layout.rotation_B_deg, layout.rotation_C_deg};
  const Vec3 centres[3] = {Vec3(layout.x_A, 0, 0), Vec3(layout.x_B, layout.y_B, layout.z_B), Vec3(layout.x_C, 0, 0)};
  const char* names[3] = {"A", "B", "C"};
  for (int k = 0; k < 3; ++k) {
    PlacementSpec placement;
    placement.name = names[k];
    placement.shape = p.shape;
    placement.position = centres[k];
    placement.rotation_deg = rotations[k];
    placement.source_line = line;
    spec.particles.push_back(placement);
  }
  const double far = 10 * (shape.crown + shape.legs), tiny = 1e-3 * shape.sphere_diameter;
  GroupSpec a, c;
  a.name = "clamp_A";
  a.particles = {"A"};
  a.box_min = Vec3(layout.x_A - far, -far, -far);
  a.box_max = Vec3(layout.x_A - tiny, far, far);
  a.motion = GroupSpec::Motion::Velocity;
  a.velocity = Vec3(-p.pull_speed, 0, 0);
  c.name = "clamp_C";
  c.particles = {"C"};
  c.box_min = Vec3(layout.x_C + tiny, -far, -far);
  c.box_max = Vec3(layout.x_C + far, far, far);
  c.motion = GroupSpec::Motion::Velocity;
  c.velocity = Vec3(p.pull_speed, 0, 0);
  // Over the ramp each clamp moves v T / 2: the separation reaches ramp_extension * l.
  a.ramp_time = c.ramp_time = p.ramp_extension * shape.crown / p.pull_speed;
  a.source_line = c.source_line = line;
  spec.groups.push_back(a);
  spec.groups.push_back(c);
}

SceneSpec to_spec(const toml::table& root, const std::string& source) {
  SceneSpec spec;
  spec.source = source;
  spec.name = str(*root.get_as<toml::table>("scene"), "name");
  if (auto* mats = root.get_as<toml::table>("materials"))
    for (auto&& [k, v] : *mats) {
      const toml::table& t = *v.as_table();
      MaterialSpec m;
      m.name = std::string(k.str());
      m.young_modulus = num(t, "young_modulus");
      m.poisson_ratio = num(t, "poisson_ratio");
      m.density = num(t, "density");
      spec.materials[m.name] = m;
    }
  if (auto* shapes = root.get_as<toml::table>("shapes"))
    for (auto&& [k, v] : *shapes) {
      const toml::table& t = *v.as_table();
      ShapeSpec s;
      s.name = std::string(k.str());
      const std::string kind = str(t, "kind");
      s.kind = kind == "staple" ? ShapeSpec::Kind::Staple : kind == "rod" ? ShapeSpec::Kind::Rod : ShapeSpec::Kind::Polyline;
      if (s.kind == ShapeSpec::Kind::Staple) {
        s.crown = num(t, "crown");
        s.legs = num(t, "legs");
        s.theta_deg = num(t, "theta");
      }
      if (s.kind == ShapeSpec::Kind::Rod) s.length = num(t, "length");
      if (s.kind == ShapeSpec::Kind::Polyline)
        for (auto& p : *t.get_as<toml::array>("points")) s.points.push_back(to_vec3(p));
      s.sphere_diameter = num(t, "sphere_diameter");
      s.spacing = num(t, "spacing");
      if (str(t, "section") == "circle") {
        s.section.kind = SectionSpec::Kind::Circle;
        s.section.diameter = num(t, "wire_diameter");
      } else {
        s.section.kind = SectionSpec::Kind::Rectangle;
        s.section.width = num(t, "wire_width");
        s.section.thickness = num(t, "wire_thickness");
      }
      s.material = str(t, "material");
      s.yield_stress = num(t, "yield_stress");
      spec.shapes[s.name] = s;
    }
  if (auto* a = root.get_as<toml::array>("particles"))
    for (auto& e : *a) {
      const toml::table& t = *e.as_table();
      PlacementSpec p;
      p.name = str(t, "name");
      p.shape = str(t, "shape");
      p.position = vec(t, "position");
      p.rotation_deg = vec(t, "rotation");
      p.source_line = t.source().begin.line;
      spec.particles.push_back(p);
    }
  if (auto* a = root.get_as<toml::array>("groups"))
    for (auto& e : *a) {
      const toml::table& t = *e.as_table();
      GroupSpec g;
      g.name = str(t, "name");
      if (auto* list = t.get_as<toml::array>("particles"))
        for (auto& n : *list) g.particles.push_back(*n.value<std::string>());
      if (t.get("box_min")) g.box_min = vec(t, "box_min");
      if (t.get("box_max")) g.box_max = vec(t, "box_max");
      g.motion = str(t, "motion") == "velocity" ? GroupSpec::Motion::Velocity : GroupSpec::Motion::Clamp;
      if (g.motion == GroupSpec::Motion::Velocity) {
        g.velocity = vec(t, "velocity");
        g.ramp_time = num(t, "ramp_time");
      }
      g.source_line = t.source().begin.line;
      spec.groups.push_back(g);
    }
  const toml::table& c = *root.get_as<toml::table>("contact");
  spec.contact.law = str(c, "law") == "hooke" ? ContactSpec::Law::Hooke : ContactSpec::Law::Hertz;
  spec.contact.normal_stiffness = num(c, "normal_stiffness");
  spec.contact.tangential_ratio = num(c, "tangential_ratio");
  spec.contact.friction = num(c, "friction");
  spec.contact.restitution = num(c, "restitution");
  spec.contact.self_contact = flag(c, "self_contact");
  if (auto* g = root.get_as<toml::table>("gravity")) spec.gravity = vec(*g, "acceleration");
  if (auto* a = root.get_as<toml::array>("walls"))
    for (auto& e : *a) {
      const toml::table& t = *e.as_table();
      WallSpec w;
      w.name = str(t, "name");
      w.point = vec(t, "point");
      w.normal = vec(t, "normal");
      spec.walls.push_back(w);
    }
  if (auto* a = root.get_as<toml::array>("rods"))
    for (auto& e : *a) {
      const toml::table& t = *e.as_table();
      RodSpec r;
      r.name = str(t, "name");
      r.x = num(t, "x");
      r.y = num(t, "y");
      r.radius = num(t, "radius");
      spec.rods.push_back(r);
    }
  const toml::table& o = *root.get_as<toml::table>("output");
  spec.output.directory = str(o, "directory");
  spec.output.vtk = flag(o, "vtk");
  spec.output.plots = flag(o, "plots");
  spec.output.snapshots = static_cast<int>(*o.get("snapshots")->value<std::int64_t>());
  const toml::table& sv = *root.get_as<toml::table>("solver");
  spec.solver.kind = str(sv, "kind") == "quasistatic" ? SolverSpec::Kind::Quasistatic : SolverSpec::Kind::Explicit;
  if (spec.solver.kind == SolverSpec::Kind::Quasistatic) {
    spec.solver.nonlinear = str(sv, "nonlinear") == "kinsol" ? SolverSpec::Nonlinear::Kinsol : SolverSpec::Nonlinear::Newton;
    spec.solver.increment = num(sv, "increment");
    spec.solver.min_increment = num(sv, "min_increment");
    spec.solver.max_increment = num(sv, "max_increment");
    spec.solver.tolerance = num(sv, "tolerance");
    spec.solver.max_iterations = static_cast<int>(*sv.get("max_iterations")->value<std::int64_t>());
    spec.solver.friction_iterations = static_cast<int>(*sv.get("friction_iterations")->value<std::int64_t>());
    spec.solver.friction_tolerance = num(sv, "friction_tolerance");
    spec.solver.friction_smoothing = num(sv, "friction_smoothing");
    spec.solver.predictor = flag(sv, "predictor");
    spec.solver.cross_check = flag(sv, "cross_check");
    spec.solver.max_slip = num(sv, "max_slip");
  }
  spec.solver.time_step = num(sv, "time_step");
  spec.solver.safety = num(sv, "safety");
  spec.solver.mass_scale = num(sv, "mass_scale");
  spec.solver.local_damping = num(sv, "local_damping");
  spec.solver.skin = num(sv, "skin");
  spec.solver.duration = num(sv, "duration");
  spec.solver.max_overlap = num(sv, "max_overlap");
  if (auto* t = root.get_as<toml::table>("pair_test")) {
    PairTestSpec p;
    p.shape = str(*t, "shape");
    p.gap_fraction = num(*t, "gap");
    p.pull_speed = num(*t, "pull_speed");
    p.max_extension = num(*t, "max_extension");
    p.release_extension = num(*t, "release_extension");
    p.sample_extension = num(*t, "sample_extension");
    p.ramp_extension = num(*t, "ramp_extension");
    spec.pair_test = p;
    place_pair_test(spec, t->source().begin.line);
  }
  return spec;
}

/// The resolved scene as TOML, sections and keys in schema order.
std::string resolved_text(const toml::table& root, const std::string& source) {
  std::ostringstream out;
  out << "# Resolved scene (every default filled in) from " << source << "\n";
  auto write_entry = [&](const Section& s, const toml::table& t) {
    for (const Key* k : schema::section_keys(s.name))
      if (const toml::node* n = t.get(k->name)) out << k->name << " = " << value_text(*n) << "\n";
  };
  for (const Section& s : schema::sections()) {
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

SceneSpec load_scene_text(const std::string& text, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    throw InputError(source_name + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": malformed TOML: " + std::string(e.description()));
  }
  Diagnostics diag(source_name);
  for (const std::string& o : overrides) apply_override(root, o, diag);

  std::vector<Entry> entries = validate_structure(root, diag);
  diag.throw_if_any();
  fill_defaults(root, entries);
  Checker{diag, root}.run();
  diag.throw_if_any();
  store_floats_as_floats(entries);

  // Wall normals are stored as unit vectors.
  if (auto* walls = root.get_as<toml::array>("walls"))
    for (auto& w : *walls) {
      toml::table& t = *w.as_table();
      const Vec3 n = to_vec3(*t.get("normal")).normalized();
      t.insert_or_assign("normal", toml::array{n.x(), n.y(), n.z()});
    }

  SceneSpec spec = to_spec(root, source_name);
  spec.resolved_toml = resolved_text(root, source_name);
  return spec;
}

SceneSpec load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return load_scene_text(text.str(), path, overrides);
}

}  // namespace tangle
