#include "src/io/state_file.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"

namespace tangle {
namespace {
constexpr char kMagic[] = "tangle state\n";
constexpr std::int64_t kVersion = 2;

template <class T>
void put_vector(std::string& out, const std::vector<T>& v, std::size_t element_bytes, const void* data) {
  const std::int64_t n = static_cast<std::int64_t>(v.size());
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(static_cast<const char*>(data), v.size() * element_bytes);
}
}  // namespace

void StateWriter::raw(const void* data, std::size_t bytes) { bytes_.append(static_cast<const char*>(data), bytes); }

void StateWriter::section(const std::string& name) { put("section " + name); }
void StateWriter::put(double v) { raw(&v, sizeof v); }
void StateWriter::put(std::int64_t v) { raw(&v, sizeof v); }
void StateWriter::put(const std::string& s) {
  put(static_cast<std::int64_t>(s.size()));
  raw(s.data(), s.size());
}
void StateWriter::put(const Vec3& v) { raw(v.data(), 3 * sizeof(double)); }
void StateWriter::put(const Quat& q) { raw(q.coeffs().data(), 4 * sizeof(double)); }
void StateWriter::put(const std::vector<double>& v) { put_vector(bytes_, v, sizeof(double), v.data()); }
void StateWriter::put(const std::vector<std::int64_t>& v) { put_vector(bytes_, v, sizeof(std::int64_t), v.data()); }
void StateWriter::put(const std::vector<int>& v) { put_vector(bytes_, v, sizeof(int), v.data()); }
void StateWriter::put(const std::vector<std::uint64_t>& v) { put_vector(bytes_, v, sizeof(std::uint64_t), v.data()); }
void StateWriter::put(const std::vector<Vec3>& v) {
  put(static_cast<std::int64_t>(v.size()));
  for (const Vec3& x : v) put(x);
}
void StateWriter::put(const std::vector<Quat>& v) {
  put(static_cast<std::int64_t>(v.size()));
  for (const Quat& q : v) put(q);
}
void StateWriter::put(const std::vector<std::pair<int, int>>& v) {
  put(static_cast<std::int64_t>(v.size()));
  for (const auto& [a, b] : v) {
    raw(&a, sizeof a);
    raw(&b, sizeof b);
  }
}

void StateWriter::write(const std::string& path) const {
  std::string file(kMagic, sizeof kMagic - 1);
  file.append(reinterpret_cast<const char*>(&kVersion), sizeof kVersion);
  file += bytes_;
  write_file_atomically(path, file);
}

StateReader::StateReader(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("state file " + path + ": cannot read it");
  bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  const std::size_t magic = sizeof kMagic - 1;
  if (bytes_.size() < magic + sizeof kVersion || bytes_.compare(0, magic, kMagic) != 0)
    throw InputError("state file " + path + ": not a tangle state file");
  at_ = magic;
  std::int64_t version = 0;
  raw(&version, sizeof version);
  if (version != kVersion)
    throw InputError("state file " + path + ": format version " + std::to_string(version) + ", this tangle reads " +
                     std::to_string(kVersion));
}

void StateReader::raw(void* data, std::size_t bytes) {
  if (bytes > bytes_.size() - at_) throw InputError("state file " + path_ + ": cut short (the file is incomplete)");
  std::memcpy(data, bytes_.data() + at_, bytes);
  at_ += bytes;
}

std::size_t StateReader::count(std::size_t element_bytes) {
  const std::int64_t n = get_int();
  if (n < 0 || static_cast<std::size_t>(n) > (bytes_.size() - at_) / element_bytes)
    throw InputError("state file " + path_ + ": cut short or damaged (a count of " + std::to_string(n) + ")");
  return static_cast<std::size_t>(n);
}

void StateReader::section(const std::string& name) {
  const std::size_t before = at_;
  std::string found;
  try {
    found = get_string();
  } catch (const InputError&) {
    found = "";
  }
  if (found != "section " + name) {
    at_ = before;
    throw InputError("state file " + path_ + ": expected the section '" + name + "', found " +
                     (found.rfind("section ", 0) == 0 ? "'" + found.substr(8) + "'" : "no section") +
                     " (a state of another kind of run, or damaged)");
  }
}

double StateReader::get_double() {
  double v;
  raw(&v, sizeof v);
  return v;
}
std::int64_t StateReader::get_int() {
  std::int64_t v;
  raw(&v, sizeof v);
  return v;
}
std::string StateReader::get_string() {
  std::string s(count(1), '\0');
  raw(s.data(), s.size());
  return s;
}
Vec3 StateReader::get_vec3() {
  Vec3 v;
  raw(v.data(), 3 * sizeof(double));
  return v;
}
Quat StateReader::get_quat() {
  Quat q;
  raw(q.coeffs().data(), 4 * sizeof(double));
  return q;
}
std::vector<double> StateReader::get_doubles() {
  std::vector<double> v(count(sizeof(double)));
  raw(v.data(), v.size() * sizeof(double));
  return v;
}
std::vector<std::int64_t> StateReader::get_ints() {
  std::vector<std::int64_t> v(count(sizeof(std::int64_t)));
  raw(v.data(), v.size() * sizeof(std::int64_t));
  return v;
}
std::vector<int> StateReader::get_int32s() {
  std::vector<int> v(count(sizeof(int)));
  raw(v.data(), v.size() * sizeof(int));
  return v;
}
std::vector<std::uint64_t> StateReader::get_uint64s() {
  std::vector<std::uint64_t> v(count(sizeof(std::uint64_t)));
  raw(v.data(), v.size() * sizeof(std::uint64_t));
  return v;
}
std::vector<Vec3> StateReader::get_vec3s() {
  std::vector<Vec3> v(count(3 * sizeof(double)));
  for (Vec3& x : v) x = get_vec3();
  return v;
}
std::vector<Quat> StateReader::get_quats() {
  std::vector<Quat> v(count(4 * sizeof(double)));
  for (Quat& q : v) q = get_quat();
  return v;
}
std::vector<std::pair<int, int>> StateReader::get_pairs() {
  std::vector<std::pair<int, int>> v(count(2 * sizeof(int)));
  for (auto& [a, b] : v) {
    raw(&a, sizeof a);
    raw(&b, sizeof b);
  }
  return v;
}

void StateReader::finish() const {
  if (at_ != bytes_.size())
    throw InputError("state file " + path_ + ": " + std::to_string(bytes_.size() - at_) +
                     " bytes beyond the state (damaged, or written by another kind of run)");
}

std::uint64_t fingerprint(const System& system) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  auto mix = [&](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ p[k]) * 1099511628211ull;
  };
  const Spheres& s = system.spheres;
  const std::size_t n = s.size();
  mix(&n, sizeof n);
  mix(s.radius.data(), n * sizeof(double));
  mix(s.particle.data(), n * sizeof(int));
  for (const Bond& b : system.bonds) {
    mix(&b.i, sizeof b.i);
    mix(&b.j, sizeof b.j);
    mix(&b.r0, sizeof b.r0);
  }
  return h;
}

void write_spheres(StateWriter& out, const System& system) {
  out.section("spheres");
  out.put(static_cast<std::int64_t>(fingerprint(system)));
  const Spheres& s = system.spheres;
  out.put(s.x);
  out.put(s.q);
  out.put(s.v);
  out.put(s.omega);
}

void read_spheres(StateReader& in, System& system) {
  in.section("spheres");
  if (static_cast<std::uint64_t>(in.get_int()) != fingerprint(system))
    throw InputError("state file " + in.path() +
                     ": written for another system (other particles, spheres, masses or bonds than this scene "
                     "builds)");
  Spheres& s = system.spheres;
  std::vector<Vec3> x = in.get_vec3s();
  std::vector<Quat> q = in.get_quats();
  std::vector<Vec3> v = in.get_vec3s(), omega = in.get_vec3s();
  if (x.size() != s.size() || q.size() != s.size() || v.size() != s.size() || omega.size() != s.size())
    throw InputError("state file " + in.path() + ": damaged sphere arrays");
  s.x = std::move(x);
  s.q = std::move(q);
  s.v = std::move(v);
  s.omega = std::move(omega);
}

}  // namespace tangle
