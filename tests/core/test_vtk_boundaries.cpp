// Boundary snapshots (walls, rods) read back through a minimal XML reader, their place in the
// .pvd collection, the extra point fields of a sphere snapshot, and the polygon of a plane cut
// to a box.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "src/core/errors.hpp"
#include "src/io/vtk.hpp"

namespace tangle {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The number in attribute name="..." of the first tag that has it.
long attribute(const std::string& xml, const std::string& name) {
  const std::size_t at = xml.find(name + "=\"");
  if (at == std::string::npos) ADD_FAILURE() << "no attribute " << name;
  return at == std::string::npos ? -1 : std::stol(xml.substr(at + name.size() + 2));
}

/// The numbers of the first DataArray after the section tag (e.g. "<Points") whose tag holds
/// Name="name" (any DataArray when name is empty).
std::vector<double> data_array(const std::string& xml, const std::string& section, const std::string& name) {
  std::size_t pos = xml.find(section);
  while (pos != std::string::npos && (pos = xml.find("<DataArray", pos)) != std::string::npos) {
    const std::size_t end = xml.find('>', pos);
    if (name.empty() || xml.substr(pos, end - pos).find("Name=\"" + name + "\"") != std::string::npos) {
      std::istringstream in(xml.substr(end + 1, xml.find('<', end) - end - 1));
      std::vector<double> values;
      for (double v; in >> v;) values.push_back(v);
      return values;
    }
    pos = end;
  }
  ADD_FAILURE() << "no DataArray " << name << " in " << section;
  return {};
}

/// A boundary snapshot as read back: points and polygons with their boundary kind and index.
struct BoundaryFile {
  long point_count = 0, polygon_count = 0;
  std::vector<Vec3> points;
  std::vector<std::vector<int>> polygons;
  std::vector<double> kinds, indices;
};

BoundaryFile read_boundaries(const std::string& path) {
  const std::string xml = read_text(path);
  BoundaryFile f;
  f.point_count = attribute(xml, "NumberOfPoints");
  f.polygon_count = attribute(xml, "NumberOfPolys");
  const std::vector<double> xyz = data_array(xml, "<Points", "");
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) f.points.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  const std::vector<double> connectivity = data_array(xml, "<Polys", "connectivity");
  std::size_t begin = 0;
  for (double offset : data_array(xml, "<Polys", "offsets")) {
    f.polygons.emplace_back(connectivity.begin() + begin, connectivity.begin() + static_cast<std::size_t>(offset));
    begin = static_cast<std::size_t>(offset);
  }
  f.kinds = data_array(xml, "<CellData", "boundary_kind");
  f.indices = data_array(xml, "<CellData", "boundary_index");
  return f;
}

std::string temp_directory(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("tangle_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

System two_spheres() {
  System system;
  system.spheres.resize(2);
  system.spheres.x = {Vec3(0.01, 0.01, 0.01), Vec3(0.02, 0.01, 0.01)};
  system.spheres.radius = {0.005, 0.005};
  system.spheres.particle = {0, 0};
  return system;
}

/// True when the corners turn counter-clockwise about the normal at every corner.
bool counter_clockwise(const VtkPolygon& polygon, const Vec3& normal) {
  const std::vector<Vec3>& c = polygon.corners;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Vec3& a = c[k];
    const Vec3& b = c[(k + 1) % c.size()];
    const Vec3& d = c[(k + 2) % c.size()];
    if ((b - a).cross(d - b).dot(normal) <= 0) return false;
  }
  return true;
}

const VtkBox kBox{Vec3(0, 0, 0), Vec3(0.1, 0.05, 0.08)};

TEST(VtkBoundaries, WallsAndRodReadBackOnTheirSurfaces) {
  const Vec3 tilted_point(0.05, 0, 0), tilted_normal(1, 0.5, 1);
  VtkBoundaries boundaries;
  boundaries.walls.push_back(clip_plane_to_box(Vec3::Zero(), Vec3(0, 0, 1), kBox));  // the floor
  boundaries.walls.push_back(clip_plane_to_box(tilted_point, tilted_normal, kBox));
  const Vec3 axis(0.03, 0.02, 0);
  const double radius = 0.004, top = 0.08;
  boundaries.rods.push_back({axis, axis + Vec3(0, 0, top), radius});
  const std::string path = temp_directory("boundaries") + "/walls_rod.vtp";
  write_boundaries_vtp(path, boundaries);

  const BoundaryFile f = read_boundaries(path);
  const std::size_t wall_corners = boundaries.walls[0].corners.size() + boundaries.walls[1].corners.size();
  EXPECT_EQ(boundaries.walls[0].corners.size(), 4u);
  EXPECT_EQ(f.point_count, static_cast<long>(wall_corners + 2 * kVtkRodSides));
  EXPECT_EQ(f.points.size(), static_cast<std::size_t>(f.point_count));
  EXPECT_EQ(f.polygon_count, 2 + kVtkRodSides + 2);  // two walls, the rod's sides and ends
  ASSERT_EQ(f.polygons.size(), static_cast<std::size_t>(f.polygon_count));
  ASSERT_EQ(f.kinds.size(), f.polygons.size());
  ASSERT_EQ(f.indices.size(), f.polygons.size());
  const Vec3 planes[2][2] = {{Vec3::Zero(), Vec3(0, 0, 1)}, {tilted_point, tilted_normal.normalized()}};
  for (std::size_t c = 0; c < f.polygons.size(); ++c) {
    const int index = static_cast<int>(f.indices[c]);
    for (int p : f.polygons[c]) {
      ASSERT_TRUE(p >= 0 && p < f.point_count);
      const Vec3& x = f.points[static_cast<std::size_t>(p)];
      if (f.kinds[c] == 0) {
        ASSERT_TRUE(index == 0 || index == 1);
        EXPECT_NEAR((x - planes[index][0]).dot(planes[index][1]), 0, 1e-15) << "wall " << index;
        EXPECT_TRUE((x.array() >= kBox.lower.array() - 1e-15).all() && (x.array() <= kBox.upper.array() + 1e-15).all())
            << x.transpose();
      } else {
        EXPECT_EQ(f.kinds[c], 1);
        EXPECT_EQ(index, 0);
        EXPECT_NEAR(std::hypot(x.x() - axis.x(), x.y() - axis.y()), radius, 1e-15);
        EXPECT_TRUE(x.z() == 0 || x.z() == top) << x.z();
      }
    }
  }
}

TEST(VtkBoundaries, CollectionListsBoundariesAsASecondPartOnlyWhenGiven) {
  const std::string dir = temp_directory("boundary_series");
  VtkSeries series(dir, "state");
  VtkBoundaries boundaries;
  boundaries.rods.push_back({Vec3(0, 0, 0), Vec3(0, 0, 1), 0.1});
  const VtkSnapshotFiles with = series.add(0.5, two_spheres(), {}, boundaries);
  const VtkSnapshotFiles without = series.add(1.0, two_spheres(), {});
  EXPECT_EQ(with.spheres, dir + "/state_000000.vtp");
  EXPECT_EQ(with.boundaries, dir + "/state_boundaries_000000.vtp");
  EXPECT_TRUE(std::filesystem::exists(with.boundaries));
  EXPECT_EQ(without.boundaries, "");
  EXPECT_FALSE(std::filesystem::exists(dir + "/state_boundaries_000001.vtp"));
  const std::string pvd = read_text(dir + "/state.pvd");
  EXPECT_NE(pvd.find("<DataSet timestep=\"0.5\" part=\"0\" file=\"state_000000.vtp\"/>"), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("<DataSet timestep=\"0.5\" part=\"1\" file=\"state_boundaries_000000.vtp\"/>"), std::string::npos);
  EXPECT_NE(pvd.find("<DataSet timestep=\"1\" part=\"0\" file=\"state_000001.vtp\"/>"), std::string::npos);
  EXPECT_EQ(pvd.find("part=\"1\" file=\"state_boundaries_000001.vtp\""), std::string::npos);
}

TEST(VtkPointFields, ExtraFieldsReadBackPerSphereAndBadOnesAreRefused) {
  const std::string path = temp_directory("point_fields") + "/fields.vtp";
  write_vtp(path, two_spheres(), {}, {{"chain_class", {0, 2}}, {"T", {1.5, 3}}});
  const std::string xml = read_text(path);
  EXPECT_EQ(data_array(xml, "<PointData", "chain_class"), (std::vector<double>{0, 2}));
  EXPECT_EQ(data_array(xml, "<PointData", "T"), (std::vector<double>{1.5, 3}));
  EXPECT_THROW(write_vtp(path, two_spheres(), {}, {{"T", {1}}}), InvariantError);
  EXPECT_THROW(write_vtp(path, two_spheres(), {}, {{"T", {1, std::nan("")}}}), InvariantError);
}

TEST(VtkBoundaries, BadGeometryIsRefused) {
  const std::string path = temp_directory("bad_boundaries") + "/bad.vtp";
  VtkBoundaries flat;
  flat.rods.push_back({Vec3::Zero(), Vec3::Zero(), 0.1});
  EXPECT_THROW(write_boundaries_vtp(path, flat), InvariantError);
  VtkBoundaries open;
  open.walls.push_back({{Vec3::Zero(), Vec3(1, 0, 0)}});
  EXPECT_THROW(write_boundaries_vtp(path, open), InvariantError);
  VtkBoundaries nan;
  nan.walls.push_back({{Vec3::Zero(), Vec3(1, 0, 0), Vec3(0, std::nan(""), 0)}});
  EXPECT_THROW(write_boundaries_vtp(path, nan), InvariantError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

// A wall on a face of the box: that face's four corners, exactly.
TEST(ClipPlaneToBox, FaceOfTheBoxComesOutExactly) {
  const VtkPolygon side = clip_plane_to_box(Vec3(0.1, 0.02, 0.03), Vec3(-1, 0, 0), kBox);
  ASSERT_EQ(side.corners.size(), 4u);
  const std::vector<Vec3> expected = {Vec3(0.1, 0, 0), Vec3(0.1, 0.05, 0), Vec3(0.1, 0.05, 0.08), Vec3(0.1, 0, 0.08)};
  for (const Vec3& e : expected)
    EXPECT_EQ(std::count(side.corners.begin(), side.corners.end(), e), 1) << e.transpose();
  EXPECT_TRUE(counter_clockwise(side, Vec3(-1, 0, 0)));
}

// x + z = 1 across [0, 2] x [0, 1] x [0, 1]: two corners of the box (x = 0, z = 1) and two
// crossings of edges along x (x = 1, z = 0).
TEST(ClipPlaneToBox, TiltedPlaneGivesItsHandComputedCorners) {
  const VtkBox box{Vec3(0, 0, 0), Vec3(2, 1, 1)};
  const Vec3 normal(1, 0, 1);
  const VtkPolygon cut = clip_plane_to_box(Vec3(1, 0.5, 0), normal, box);
  ASSERT_EQ(cut.corners.size(), 4u);
  for (const Vec3& e : {Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 1), Vec3(0, 0, 1)})
    EXPECT_EQ(std::count(cut.corners.begin(), cut.corners.end(), e), 1) << e.transpose();
  EXPECT_TRUE(counter_clockwise(cut, normal));
}

// The plane through the centre of the unit cube normal to its diagonal: the regular hexagon
// through the midpoints of six edges.
TEST(ClipPlaneToBox, DiagonalPlaneOfACubeIsAHexagon) {
  const VtkBox cube{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  const Vec3 normal(1, 1, 1);
  const VtkPolygon cut = clip_plane_to_box(Vec3(0.5, 0.5, 0.5), normal, cube);
  ASSERT_EQ(cut.corners.size(), 6u);
  for (const Vec3& e : {Vec3(1, 0.5, 0), Vec3(1, 0, 0.5), Vec3(0.5, 0, 1), Vec3(0, 0.5, 1), Vec3(0, 1, 0.5),
                        Vec3(0.5, 1, 0)}) {
    const auto near = [&](const Vec3& c) { return (c - e).norm() < 1e-15; };
    EXPECT_EQ(std::count_if(cut.corners.begin(), cut.corners.end(), near), 1) << e.transpose();
  }
  EXPECT_TRUE(counter_clockwise(cut, normal));
}

TEST(ClipPlaneToBox, PlaneMissingOrTouchingTheBoxGivesNoPolygon) {
  const VtkBox cube{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  EXPECT_TRUE(clip_plane_to_box(Vec3(0, 0, 2), Vec3(0, 0, 1), cube).corners.empty());
  EXPECT_TRUE(clip_plane_to_box(Vec3(0, 0, 1), Vec3(0, -1, 1), cube).corners.empty());  // an edge
  EXPECT_TRUE(clip_plane_to_box(Vec3(1, 1, 1), Vec3(1, 1, 1), cube).corners.empty());  // a corner
}

}  // namespace
}  // namespace tangle
