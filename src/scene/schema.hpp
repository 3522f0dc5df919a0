#pragma once
// The scene schema: every key a scene file may hold, with its type, default, unit, bounds
// and one-line documentation. The one source of truth for scene keys: the loader validates
// against it and fills defaults from it, and the key reference (docs/scene-keys.md,
// `tangle keys`) is generated from it.
#include <optional>
#include <string>
#include <vector>

namespace tangle::schema {

/// How a top-level section is laid out in TOML.
enum class Layout {
  Table,          ///< [contact]                 keys: contact.friction
  NamedTables,    ///< [materials.NAME]          keys: materials.*.density
  ArrayOfTables,  ///< [[particles]]             keys: particles[].position
};

struct Section {
  std::string name;  ///< "contact", "materials", "particles", ...
  Layout layout = Layout::Table;
  bool defaults_when_absent = false;  ///< absent Table section: created with its defaults
  std::string doc;
  /// The pattern prefix of this section's keys: "contact.", "materials.*.", "particles[].".
  std::string key_prefix() const;
};

enum class Type { Float, Int, Bool, String, Enum, Vec3, Vec3List, StringList };

/// A bound of a numeric key (a float, or each component of a vector it applies to).
struct Bound {
  double value = 0;
  bool closed = false;  ///< true: the bound itself is allowed
};

enum class Presence {
  Required,  ///< must be given
  Default,   ///< default_toml is used when absent
  Derived,   ///< absent: computed from other keys (see default_doc)
  Optional,  ///< absent: nothing (see default_doc for what that means)
};

struct Key {
  std::string section;  ///< owning section name
  std::string name;     ///< key name inside one entry of the section
  Type type = Type::Float;
  std::vector<std::string> choices;  ///< Enum only
  Presence presence = Presence::Default;
  std::string default_toml;          ///< Presence::Default: the default as a TOML value
  std::string default_doc;           ///< Derived/Optional: what an absent key means
  std::string unit;                  ///< SI unit, "-" for dimensionless, "" for non-numbers
  std::optional<Bound> min, max;     ///< Float and Int only
  /// The key applies only when the entry's `when_key` has one of `when_values`
  /// (e.g. `crown` when kind = "staple"); empty when_key = always.
  std::string when_key;
  std::vector<std::string> when_values;
  std::string doc;

  std::string pattern() const;  ///< "materials.*.young_modulus", "particles[].position", ...
  std::string type_name() const;  ///< "float", "enum (hertz, hooke)", "vec3", ...
  std::string bounds_text() const;  ///< "(0, 180)", "[0, inf)", "" when unbounded
  std::string default_text() const;  ///< what the key reference shows as the default
};

const std::vector<Section>& sections();
const std::vector<Key>& keys();

const Section* find_section(const std::string& name);
/// The key `name` of section `section`, or nullptr.
const Key* find_key(const std::string& section, const std::string& name);
/// The keys of one section, in schema order.
std::vector<const Key*> section_keys(const std::string& section);

/// The Markdown key reference (the text of docs/scene-keys.md).
std::string key_reference_markdown();

/// The closest of `candidates` to `word` (edit distance), or "" when none is close.
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace tangle::schema
