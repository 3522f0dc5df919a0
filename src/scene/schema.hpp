#pragma once
// The scene schema: every key a scene file may hold, with its type, default, unit, bounds and
// one-line documentation (docs/design.md §8.3). Each layer declares the keys it reads, once,
// in its own file (the scene's own sections here, shape kinds in src/scene/shapes/, the model's
// in models/, the solvers' in solvers/, each protocol's in its file); protocols/scene.cpp
// composes them into the one Schema the loader validates against, fills defaults from and
// generates the key reference (docs/scene-keys.md, `tangle keys`) from.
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
  Derived,   ///< absent: computed from other keys (see derivation and default_doc)
  Optional,  ///< absent: nothing (see default_doc for what that means)
};

/// How a Derived key's value is computed when absent.
enum class Derivation {
  CopyOf,       ///< the value of another key of the same entry (derivation_arg)
  IndexedName,  ///< derivation_arg followed by the entry's index: "p0", "p1", ...
  OnlyEntryOf,  ///< the name of the only entry of the [section.NAME] tables derivation_arg
};

struct Key {
  std::string section;  ///< owning section name
  std::string name;     ///< key name inside one entry of the section
  Type type = Type::Float;
  std::vector<std::string> choices;  ///< Enum only
  Presence presence = Presence::Default;
  std::string default_toml;          ///< Presence::Default: the default as a TOML value
  std::string default_doc;           ///< Derived/Optional: what an absent key means
  Derivation derivation = Derivation::CopyOf;  ///< Derived only
  std::string derivation_arg;                  ///< Derived only
  std::string unit;                  ///< SI unit, "-" for dimensionless, "" for non-numbers
  std::optional<Bound> min, max;     ///< Float and Int only
  /// The key applies only when the entry's `when_key` has one of `when_values`
  /// (e.g. `crown` when kind = "staple"); empty when_key = always.
  std::string when_key;
  std::vector<std::string> when_values;
  std::string doc;
  Layout section_layout = Layout::Table;  ///< set by Schema::add from the section

  std::string pattern() const;      ///< "materials.*.young_modulus", "particles[].position", ...
  std::string type_name() const;    ///< "float", "enum (hertz, hooke)", "vec3", ...
  std::string bounds_text() const;  ///< "(0, 180)", "[0, inf)", "" when unbounded
  std::string default_text() const; ///< what the key reference shows as the default
  /// The default as a number (Float or Int keys with Presence::Default).
  double default_number() const;
  /// The default as text (String or Enum keys with Presence::Default).
  std::string default_string() const;
  /// The default of a Bool key with Presence::Default.
  bool default_flag() const;
  /// What is wrong with a number given for this key ("must be > 0"), or "" when it is
  /// within the bounds (finite, of a magnitude a scene admits and, for Int keys, integral).
  std::string bound_problem(double value) const;
};

/// Every scene number is 0 or of a magnitude in [kSmallestMagnitude, kLargestMagnitude]: wider
/// than any physical quantity in SI units, narrow enough that products of a few of them stay
/// finite and no denormal or overflowing value reaches the physics.
constexpr double kSmallestMagnitude = 1e-30, kLargestMagnitude = 1e30;
/// Every scene integer (a count) and every vector component lies within +-kLargestCount: the
/// counts fit in an int, and coordinates keep a resolution far below any sphere.
constexpr double kLargestCount = 1e9;
/// The largest size of a particle, a sphere or a wire section [m]: far above any grain.
constexpr double kLargestParticleSize = 10.0;

// ---- building keys (declarations read as one line per key) ----------------------------------

Bound open(double v);
Bound closed(double v);
/// A float key; an empty default makes it required.
Key flt(std::string section, std::string name, std::string default_toml, std::string unit, std::string doc);
/// A key of another type; an empty default makes it required.
Key of_type(Type type, std::string section, std::string name, std::string default_toml, std::string unit,
            std::string doc);
Key enm(std::string section, std::string name, std::vector<std::string> choices, std::string default_toml,
        std::string doc);
/// Derived: absent, the value of key `other` of the same entry.
Key copy_of(Key k, std::string other);
/// Derived: absent, `prefix` followed by the entry's index in its array section.
Key named_by_index(Key k, std::string prefix);
/// Derived: absent, the name of the only [section.NAME] table (an error when there are several).
Key only_entry_of(Key k, std::string section);
Key optional(Key k, std::string what);
Key bounded(Key k, std::optional<Bound> min, std::optional<Bound> max = std::nullopt);
Key when(Key k, std::string key, std::vector<std::string> values);

/// Sections and keys, each declared once.
class Schema {
 public:
  /// Appends a section; an InvariantError when one of that name exists.
  void add(Section section);
  /// Appends a key; an InvariantError when its section is unknown or the key exists.
  void add(Key key);
  void add(const std::vector<Key>& keys);

  const std::vector<Section>& sections() const { return sections_; }
  const std::vector<Key>& keys() const { return keys_; }
  const Section* find_section(const std::string& name) const;
  /// The key `name` of section `section`, or nullptr.
  const Key* find_key(const std::string& section, const std::string& name) const;
  /// The key or an InvariantError (code asking for a key it declared).
  const Key& key(const std::string& section, const std::string& name) const;
  /// The keys of one section, in declaration order.
  std::vector<const Key*> section_keys(const std::string& section) const;
  /// The Markdown key reference (the text of docs/scene-keys.md).
  std::string key_reference_markdown() const;

 private:
  std::vector<Section> sections_;
  std::vector<Key> keys_;
};

/// The closest of `candidates` to `word` (edit distance), or "" when none is close.
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace tangle::schema
