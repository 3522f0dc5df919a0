#include "src/io/vtk.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"

namespace tangle {
namespace {

void put_point(std::ostringstream& out, const Vec3& v) {
  out << format_number(v.x()) << ' ' << format_number(v.y()) << ' ' << format_number(v.z()) << '\n';
}

void put_vec(std::ostringstream& out, const Vec3& v, const char* what, std::size_t i) {
  if (!v.allFinite()) throw InvariantError(std::string("non-finite ") + what + " of sphere " + std::to_string(i));
  put_point(out, v);
}

// Sorts the corners of a convex polygon counter-clockwise seen from the normal's side, by their
// angle about the centre.
void order_around(std::vector<Vec3>& corners, const Vec3& normal) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : corners) centre += p / static_cast<double>(corners.size());
  const Vec3 u = normal.unitOrthogonal(), v = normal.normalized().cross(u);
  const auto angle = [&](const Vec3& p) { return std::atan2((p - centre).dot(v), (p - centre).dot(u)); };
  std::sort(corners.begin(), corners.end(), [&](const Vec3& p, const Vec3& q) { return angle(p) < angle(q); });
}

/// A Float64 point array of one scalar per sphere.
void put_field(std::ostringstream& out, const VtkPointField& field, std::size_t spheres) {
  TANGLE_CHECK(field.values.size() == spheres, "point field '" + field.name + "' differs from the sphere count");
  out << "<DataArray type=\"Float64\" Name=\"" << field.name << "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < spheres; ++i) {
    if (!std::isfinite(field.values[i]))
      throw InvariantError("non-finite " + field.name + " of sphere " + std::to_string(i));
    out << format_number(field.values[i]) << '\n';
  }
  out << "</DataArray>\n";
}

}  // namespace

void write_vtp(const std::string& path, const System& system, const std::vector<Vec3>& forces,
               const std::vector<VtkPointField>& fields) {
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
  out << "</DataArray>\n";
  for (const VtkPointField& field : fields) put_field(out, field, n);
  out << "</PointData>\n";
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

VtkPolygon clip_plane_to_box(const Vec3& point, const Vec3& normal, const VtkBox& box) {
  TANGLE_CHECK(point.allFinite() && normal.allFinite() && normal.norm() > 0, "a plane needs a finite point and normal");
  TANGLE_CHECK((box.lower.array() < box.upper.array()).all(), "a box needs its lower corner below its upper one");
  // Corner c of the box takes the upper coordinate along axis a where bit a of c is set. The
  // polygon's corners are the box corners on the plane, taken as they are (so a face comes out
  // exactly), and the points where the plane crosses an edge between two corners.
  Vec3 corner[8];
  double side[8];
  for (int c = 0; c < 8; ++c) {
    for (int a = 0; a < 3; ++a) corner[c][a] = (c >> a & 1) ? box.upper[a] : box.lower[a];
    side[c] = (corner[c] - point).dot(normal);
  }
  VtkPolygon polygon;
  for (int c = 0; c < 8; ++c) {
    if (side[c] == 0) polygon.corners.push_back(corner[c]);
    for (int a = 0; a < 3; ++a) {
      const int d = c | 1 << a;
      if (d != c && side[c] * side[d] < 0)
        polygon.corners.push_back(corner[c] + (corner[d] - corner[c]) * (side[c] / (side[c] - side[d])));
    }
  }
  if (polygon.corners.size() < 3) return {};
  order_around(polygon.corners, normal);
  return polygon;
}

namespace {

/// Boundaries as polygons over one point list, with each polygon's boundary kind and index.
struct BoundaryMesh {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> polygons;
  std::vector<int> kinds, indices;

  void add_polygon(std::vector<int> polygon, int kind, int index) {
    polygons.push_back(std::move(polygon));
    kinds.push_back(kind);
    indices.push_back(index);
  }
  void add_wall(const VtkPolygon& wall, int index);
  void add_rod(const VtkCylinder& rod, int index);
};

void BoundaryMesh::add_wall(const VtkPolygon& wall, int index) {
  const std::string what = "wall " + std::to_string(index);
  TANGLE_CHECK(wall.corners.size() >= 3, what + " has fewer than three corners");
  std::vector<int> polygon;
  for (const Vec3& p : wall.corners) {
    TANGLE_CHECK(p.allFinite(), "non-finite corner of " + what);
    polygon.push_back(static_cast<int>(points.size()));
    points.push_back(p);
  }
  add_polygon(std::move(polygon), 0, index);
}

// The two rings of kVtkRodSides points around the end centres, then the side quads and the end
// faces, all ordered counter-clockwise seen from outside.
void BoundaryMesh::add_rod(const VtkCylinder& rod, int index) {
  const std::string what = "rod " + std::to_string(index);
  const Vec3 axis = rod.top - rod.bottom;
  TANGLE_CHECK(axis.allFinite() && rod.bottom.allFinite() && std::isfinite(rod.radius), "non-finite " + what);
  TANGLE_CHECK(axis.norm() > 0 && rod.radius > 0, what + " has no length or no radius");
  const Vec3 u = axis.unitOrthogonal(), v = axis.normalized().cross(u);
  const int first = static_cast<int>(points.size()), n = kVtkRodSides;
  for (const Vec3& centre : {rod.bottom, rod.top})
    for (int k = 0; k < n; ++k) {
      const double theta = 2 * M_PI * k / n;
      points.push_back(centre + rod.radius * (std::cos(theta) * u + std::sin(theta) * v));
    }
  std::vector<int> bottom, top;
  for (int k = 0; k < n; ++k) {
    const int next = (k + 1) % n;
    add_polygon({first + k, first + next, first + n + next, first + n + k}, 1, index);
    bottom.push_back(first + n - 1 - k);
    top.push_back(first + n + k);
  }
  add_polygon(bottom, 1, index);
  add_polygon(top, 1, index);
}

void put_ints(std::ostringstream& out, const char* name, const std::vector<int>& values) {
  out << "<DataArray type=\"Int32\" Name=\"" << name << "\" format=\"ascii\">\n";
  for (int value : values) out << value << '\n';
  out << "</DataArray>\n";
}

}  // namespace

void write_boundaries_vtp(const std::string& path, const VtkBoundaries& boundaries) {
  BoundaryMesh mesh;
  for (std::size_t i = 0; i < boundaries.walls.size(); ++i) mesh.add_wall(boundaries.walls[i], static_cast<int>(i));
  for (std::size_t i = 0; i < boundaries.rods.size(); ++i) mesh.add_rod(boundaries.rods[i], static_cast<int>(i));
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
      << "<Piece NumberOfPoints=\"" << mesh.points.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\""
      << " NumberOfStrips=\"0\" NumberOfPolys=\"" << mesh.polygons.size() << "\">\n";
  out << "<CellData Scalars=\"boundary_kind\">\n";
  put_ints(out, "boundary_kind", mesh.kinds);
  put_ints(out, "boundary_index", mesh.indices);
  out << "</CellData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : mesh.points) put_point(out, p);
  out << "</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  std::vector<int> offsets;
  for (const std::vector<int>& polygon : mesh.polygons) {
    for (std::size_t k = 0; k < polygon.size(); ++k) out << polygon[k] << (k + 1 < polygon.size() ? ' ' : '\n');
    offsets.push_back((offsets.empty() ? 0 : offsets.back()) + static_cast<int>(polygon.size()));
  }
  out << "</DataArray>\n";
  put_ints(out, "offsets", offsets);
  out << "</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  write_file_atomically(path, out.str());
}

VtkSeries::VtkSeries(std::string directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {}

VtkSnapshotFiles VtkSeries::add(double time, const System& system, const std::vector<Vec3>& forces,
                                const VtkBoundaries& boundaries, const std::vector<VtkPointField>& fields) {
  char number[16];
  std::snprintf(number, sizeof number, "%06zu", entries_.size());
  Entry entry{time, stem_ + "_" + number + ".vtp", ""};
  write_vtp(directory_ + "/" + entry.spheres, system, forces, fields);
  if (!boundaries.empty()) {
    entry.boundaries = stem_ + "_boundaries_" + number + ".vtp";
    write_boundaries_vtp(directory_ + "/" + entry.boundaries, boundaries);
  }
  entries_.push_back(entry);
  write_collection();
  return {directory_ + "/" + entry.spheres, entry.boundaries.empty() ? "" : directory_ + "/" + entry.boundaries};
}

void VtkSeries::restore(std::vector<Entry> entries) {
  entries_ = std::move(entries);
  write_collection();
}

void VtkSeries::write_collection() const {
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const Entry& e : entries_) {
    const std::string timestep = "<DataSet timestep=\"" + format_number(e.time) + "\" part=\"";
    pvd << timestep << "0\" file=\"" << e.spheres << "\"/>\n";
    if (!e.boundaries.empty()) pvd << timestep << "1\" file=\"" << e.boundaries << "\"/>\n";
  }
  pvd << "</Collection>\n</VTKFile>\n";
  write_file_atomically(directory_ + "/" + stem_ + ".pvd", pvd.str());
}

}  // namespace tangle
