#pragma once
// Checkpoints: the whole state of a run in one binary file, so that a killed run resumes where
// it stopped and a poured pile is pulled many times. The writer collects named sections of
// raw values (the machine's own byte order and doubles, bit for bit: a resumed run continues
// exactly); the file is written atomically, so a kill while writing leaves the previous
// checkpoint. The reader checks each section's name and the file's end, and refuses a file
// that is not a tangle state, of another format version, or cut short (InputError naming it).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "src/core/state.hpp"
#include "src/core/types.hpp"

namespace tangle {

class StateWriter {
 public:
  /// Starts a named section; the reader must ask for the same names in the same order.
  void section(const std::string& name);
  void put(double v);
  void put(std::int64_t v);
  void put(const std::string& s);
  void put(const Vec3& v);
  void put(const Quat& q);
  void put(const std::vector<double>& v);
  void put(const std::vector<std::int64_t>& v);
  void put(const std::vector<int>& v);
  void put(const std::vector<std::uint64_t>& v);
  void put(const std::vector<Vec3>& v);
  void put(const std::vector<Quat>& v);
  void put(const std::vector<std::pair<int, int>>& v);
  /// Writes the file atomically (temporary file and rename).
  void write(const std::string& path) const;

 private:
  void raw(const void* data, std::size_t bytes);
  std::string bytes_;
};

class StateReader {
 public:
  /// Reads the whole file; InputError when it cannot be read or is not a tangle state file of
  /// this format version.
  explicit StateReader(const std::string& path);
  /// The next section must be `name` (InputError naming both otherwise).
  void section(const std::string& name);
  double get_double();
  std::int64_t get_int();
  std::string get_string();
  Vec3 get_vec3();
  Quat get_quat();
  std::vector<double> get_doubles();
  std::vector<std::int64_t> get_ints();
  std::vector<int> get_int32s();
  std::vector<std::uint64_t> get_uint64s();
  std::vector<Vec3> get_vec3s();
  std::vector<Quat> get_quats();
  std::vector<std::pair<int, int>> get_pairs();
  /// InputError unless every byte has been read.
  void finish() const;
  const std::string& path() const { return path_; }

 private:
  void raw(void* data, std::size_t bytes);
  std::size_t count(std::size_t element_bytes);
  std::string path_, bytes_;
  std::size_t at_ = 0;
};

/// A fingerprint of a system's geometry (sphere radii and particles, bonds and their rest
/// lengths): a state is refused by a system with another fingerprint. Masses are left out, so
/// a pile poured at one mass scaling can be pulled at another.
std::uint64_t fingerprint(const System& system);

/// The system's fingerprint and its spheres' poses and velocities.
void write_spheres(StateWriter& out, const System& system);
/// Reads them into a system with the same fingerprint (InputError otherwise, saying so).
void read_spheres(StateReader& in, System& system);

}  // namespace tangle
