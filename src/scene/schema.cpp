// Scene keys: their builders, their checks, the composed schema and the key reference.
#include "src/scene/schema.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <toml++/toml.h>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle::schema {

Bound open(double v) { return {v, false}; }
Bound closed(double v) { return {v, true}; }

Key flt(std::string section, std::string name, std::string def, std::string unit, std::string doc) {
  Key k;
  k.section = std::move(section);
  k.name = std::move(name);
  k.type = Type::Float;
  if (def.empty()) {
    k.presence = Presence::Required;
  } else {
    k.default_toml = std::move(def);
  }
  k.unit = std::move(unit);
  k.doc = std::move(doc);
  return k;
}

Key of_type(Type type, std::string section, std::string name, std::string def, std::string unit,
            std::string doc) {
  Key k = flt(std::move(section), std::move(name), std::move(def), std::move(unit), std::move(doc));
  k.type = type;
  return k;
}

Key enm(std::string section, std::string name, std::vector<std::string> choices, std::string def,
        std::string doc) {
  Key k = of_type(Type::Enum, std::move(section), std::move(name), std::move(def), "", std::move(doc));
  k.choices = std::move(choices);
  return k;
}

namespace {
Key derived(Key k, std::string doc, Derivation how, std::string arg) {
  k.presence = Presence::Derived;
  k.default_toml.clear();
  k.default_doc = std::move(doc);
  k.derivation = how;
  k.derivation_arg = std::move(arg);
  return k;
}
}  // namespace

Key copy_of(Key k, std::string other) {
  std::string doc = other;
  return derived(std::move(k), std::move(doc), Derivation::CopyOf, std::move(other));
}

Key named_by_index(Key k, std::string prefix) {
  std::string doc = "\"" + prefix + "0\", \"" + prefix + "1\", ... by position in the file";
  return derived(std::move(k), std::move(doc), Derivation::IndexedName, std::move(prefix));
}

Key only_entry_of(Key k, std::string section) {
  return derived(std::move(k), "the only entry of [" + section + ".NAME], when exactly one is defined",
                 Derivation::OnlyEntryOf, std::move(section));
}

Key optional(Key k, std::string what) {
  k.presence = Presence::Optional;
  k.default_toml.clear();
  k.default_doc = std::move(what);
  return k;
}

Key bounded(Key k, std::optional<Bound> min, std::optional<Bound> max) {
  k.min = min;
  k.max = max;
  return k;
}

Key when(Key k, std::string key, std::vector<std::string> values) {
  k.when_key = std::move(key);
  k.when_values = std::move(values);
  return k;
}

namespace {

std::string bound_value_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return number_text(v);
}

/// The default of a key parsed as a TOML value.
toml::table parsed_default(const Key& k) {
  TANGLE_CHECK(k.presence == Presence::Default, "key '" + k.pattern() + "' has no default value");
  return toml::parse(std::string_view("v = " + k.default_toml));
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string Section::key_prefix() const {
  switch (layout) {
    case Layout::Table: return name + ".";
    case Layout::NamedTables: return name + ".*.";
    case Layout::ArrayOfTables: return name + "[].";
  }
  return name + ".";
}

std::string Key::pattern() const {
  switch (section_layout) {
    case Layout::Table: return section + "." + name;
    case Layout::NamedTables: return section + ".*." + name;
    case Layout::ArrayOfTables: return section + "[]." + name;
  }
  return section + "." + name;
}

std::string Key::type_name() const {
  switch (type) {
    case Type::Float: return "float";
    case Type::Int: return "integer";
    case Type::Bool: return "bool";
    case Type::String: return "string";
    case Type::Vec3: return "vec3";
    case Type::Vec3List: return "list of vec3";
    case Type::StringList: return "list of strings";
    case Type::Enum: {
      std::string s = "enum (";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s + ")";
    }
  }
  return "?";
}

std::string Key::bounds_text() const {
  if (!min && !max) return "";
  std::string s = min ? (min->closed ? "[" : "(") + bound_value_text(min->value) : "(-inf";
  s += ", ";
  s += max ? bound_value_text(max->value) + (max->closed ? "]" : ")") : "inf)";
  return s;
}

std::string Key::default_text() const {
  switch (presence) {
    case Presence::Required: return "required";
    case Presence::Default: return "`" + default_toml + "`";
    case Presence::Derived: return "= " + default_doc;
    case Presence::Optional: return "none: " + default_doc;
  }
  return "";
}

double Key::default_number() const {
  const toml::table t = parsed_default(*this);
  const auto v = t.get("v")->value<double>();
  TANGLE_CHECK(v.has_value(), "key '" + pattern() + "' has no numeric default");
  return *v;
}

std::string Key::default_string() const {
  const toml::table t = parsed_default(*this);
  const auto v = t.get("v")->value<std::string>();
  TANGLE_CHECK(v.has_value(), "key '" + pattern() + "' has no text default");
  return *v;
}

bool Key::default_flag() const {
  const toml::table t = parsed_default(*this);
  const auto v = t.get("v")->value<bool>();
  TANGLE_CHECK(v.has_value(), "key '" + pattern() + "' has no bool default");
  return *v;
}

std::string Key::bound_problem(double v) const {
  if (!std::isfinite(v)) return "must be finite";
  if (type == Type::Int && v != std::floor(v)) return "must be an integer";
  if (type == Type::Int && std::abs(v) > kLargestCount) return "must be within +-" + bound_value_text(kLargestCount);
  if (std::abs(v) > kLargestMagnitude || (v != 0 && std::abs(v) < kSmallestMagnitude))
    return "must be 0 or of a magnitude in [" + bound_value_text(kSmallestMagnitude) + ", " +
           bound_value_text(kLargestMagnitude) + "]";
  const bool lo = !min || (min->closed ? v >= min->value : v > min->value);
  const bool hi = !max || (max->closed ? v <= max->value : v < max->value);
  if (lo && hi) return "";
  if (min && max) return "must be in " + bounds_text();
  if (min) return std::string("must be ") + (min->closed ? ">= " : "> ") + bound_value_text(min->value);
  return std::string("must be ") + (max->closed ? "<= " : "< ") + bound_value_text(max->value);
}

void Schema::add(Section section) {
  TANGLE_CHECK(!find_section(section.name), "scene section [" + section.name + "] is declared twice");
  sections_.push_back(std::move(section));
}

void Schema::add(Key key) {
  const Section* s = find_section(key.section);
  TANGLE_CHECK(s != nullptr, "key '" + key.name + "' of an undeclared section [" + key.section + "]");
  key.section_layout = s->layout;
  TANGLE_CHECK(!find_key(key.section, key.name), "scene key '" + key.pattern() + "' is declared twice");
  keys_.push_back(std::move(key));
}

void Schema::add(const std::vector<Key>& keys) {
  for (const Key& k : keys) add(k);
}

const Section* Schema::find_section(const std::string& name) const {
  for (const Section& s : sections_)
    if (s.name == name) return &s;
  return nullptr;
}

const Key* Schema::find_key(const std::string& section, const std::string& name) const {
  for (const Key& k : keys_)
    if (k.section == section && k.name == name) return &k;
  return nullptr;
}

const Key& Schema::key(const std::string& section, const std::string& name) const {
  const Key* k = find_key(section, name);
  TANGLE_CHECK(k != nullptr, "no scene key '" + section + "." + name + "' is declared");
  return *k;
}

std::vector<const Key*> Schema::section_keys(const std::string& section) const {
  std::vector<const Key*> out;
  for (const Key& k : keys_)
    if (k.section == section) out.push_back(&k);
  return out;
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string Schema::key_reference_markdown() const {
  std::ostringstream md;
  md << "# Scene keys\n\n"
     << "Every key a tangle scene file (TOML) may hold, generated from the scene schema (each key is "
        "declared once, by the part of tangle that reads it; `tangle keys` prints this text, and a test "
        "keeps this file equal to it).\n\n"
     << "Units are SI; angles are in degrees. Bounds are intervals: `(` and `)` exclude the bound, "
        "`[` and `]` include it; floats must be finite. An unknown key, a key of the wrong type, a "
        "missing required key or a value out of bounds is an error naming the file, line and column. "
        "Any key can be overridden on the command line with `--set KEY=VALUE` (a TOML value; a bare "
        "word is a string), e.g. `--set shapes.staple.theta=60` or `--set particles[0].position=[0,0,1e-3]`.\n";
  for (const Section& s : sections_) {
    md << "\n## ";
    switch (s.layout) {
      case Layout::Table: md << "`[" << s.name << "]`"; break;
      case Layout::NamedTables: md << "`[" << s.name << ".NAME]`"; break;
      case Layout::ArrayOfTables: md << "`[[" << s.name << "]]`"; break;
    }
    md << "\n\n" << s.doc;
    if (s.layout == Layout::Table && s.defaults_when_absent) md << " The section may be omitted (all defaults).";
    md << "\n\n| key | type | default | unit | bounds | meaning |\n|---|---|---|---|---|---|\n";
    for (const Key* k : section_keys(s.name)) {
      std::string doc = k->doc;
      if (!k->when_key.empty()) {
        doc += " Only for " + k->when_key + " = ";
        for (std::size_t i = 0; i < k->when_values.size(); ++i)
          doc += (i ? " or " : "") + std::string("\"") + k->when_values[i] + "\"";
        doc += ".";
      }
      md << "| `" << k->pattern() << "` | " << k->type_name() << " | " << k->default_text() << " | "
         << (k->unit.empty() ? "" : k->unit) << " | " << k->bounds_text() << " | " << doc << " |\n";
    }
  }
  return md.str();
}

}  // namespace tangle::schema
