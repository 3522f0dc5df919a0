#include "src/io/vtk.hpp"

#include <cstdio>
#include <sstream>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"

namespace tangle {
namespace {

void put_vec(std::ostringstream& out, const Vec3& v, const char* what, std::size_t i) {
  if (!v.allFinite()) throw InvariantError(std::string("non-finite ") + what + " of sphere " + std::to_string(i));
  out << format_number(v.x()) << ' ' << format_number(v.y()) << ' ' << format_number(v.z()) << '\n';
}

}  // namespace

void write_vtp(const std::string& path, const System& system, const std::vector<Vec3>& forces) {
  const Spheres& s = system.spheres;
  const std::size_t n = s.size();
  TANGLE_CHECK(forces.empty() || forces.size() == n, "force array size differs from the sphere count");
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
      << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\""
      << system.bonds.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  out << "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  out << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << format_number(s.radius[i]) << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"particle_id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << s.particle[i] << '\n';
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) put_vec(out, s.v[i], "velocity", i);
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) put_vec(out, forces.empty() ? Vec3::Zero() : forces[i], "force", i);
  out << "</DataArray>\n</PointData>\n";
  out << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) put_vec(out, s.x[i], "position", i);
  out << "</DataArray>\n</Points>\n";
  out << "<Verts>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << i << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << i + 1 << '\n';
  out << "</DataArray>\n</Verts>\n";
  out << "<Lines>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const Bond& b : system.bonds) out << b.i << ' ' << b.j << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < system.bonds.size(); ++k) out << 2 * (k + 1) << '\n';
  out << "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  write_file_atomically(path, out.str());
}

VtkSeries::VtkSeries(std::string directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {}

std::string VtkSeries::add(double time, const System& system, const std::vector<Vec3>& forces) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06zu.vtp", stem_.c_str(), entries_.size());
  write_vtp(directory_ + "/" + name, system, forces);
  entries_.emplace_back(time, name);
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, file] : entries_)
    pvd << "<DataSet timestep=\"" << format_number(t) << "\" part=\"0\" file=\"" << file << "\"/>\n";
  pvd << "</Collection>\n</VTKFile>\n";
  write_file_atomically(directory_ + "/" + stem_ + ".pvd", pvd.str());
  return directory_ + "/" + name;
}

}  // namespace tangle
