#pragma once
// VTK XML PolyData (.vtp) snapshots of the spheres (points with radius, particle id,
// velocity, force) and of the bonds (lines), optionally with the boundaries (walls as
// polygons, rods as closed cylinders) in a file of their own, plus a .pvd collection that
// ParaView opens as a time series of both.
#include <string>
#include <vector>

#include "src/core/state.hpp"

namespace tangle {

/// A scalar per sphere written as a point field of a snapshot (e.g. a value of its particle).
struct VtkPointField {
  std::string name;
  std::vector<double> values;  ///< one per sphere
};

/// Writes one snapshot with the given extra point fields. forces may be empty (then zeros are
/// written). Throws InvariantError on a non-finite value instead of writing it.
void write_vtp(const std::string& path, const System& system, const std::vector<Vec3>& forces,
               const std::vector<VtkPointField>& fields = {});

/// A flat convex polygon, corners in order around its edge [m]: a wall cut to a box.
struct VtkPolygon {
  std::vector<Vec3> corners;
};

/// A closed cylinder between the centres of its end faces [m]: a rod over a height.
struct VtkCylinder {
  Vec3 bottom, top;
  double radius = 0;  ///< [m]
};

/// The boundaries of a snapshot as plain geometry.
struct VtkBoundaries {
  std::vector<VtkPolygon> walls;
  std::vector<VtkCylinder> rods;
  bool empty() const { return walls.empty() && rods.empty(); }
};

/// An axis-aligned box from its lower to its upper corner [m].
struct VtkBox {
  Vec3 lower, upper;
};

/// The polygon where the plane through point with the given normal cuts the box, corners
/// counter-clockwise seen from the normal's side; no corners when the plane misses the box or
/// only touches an edge or a corner. A plane holding a face of the box gives that face exactly.
VtkPolygon clip_plane_to_box(const Vec3& point, const Vec3& normal, const VtkBox& box);

/// Sides around a rod's tessellated cylinder.
constexpr int kVtkRodSides = 24;

/// Writes the boundaries: walls as polygons, rods as closed cylinders of kVtkRodSides faces,
/// with the cell fields boundary_kind (0 wall, 1 rod) and boundary_index (within its kind).
/// Throws InvariantError on a non-finite coordinate, a wall of fewer than three corners or a
/// rod of no length or radius.
void write_boundaries_vtp(const std::string& path, const VtkBoundaries& boundaries);

/// The files of one snapshot.
struct VtkSnapshotFiles {
  std::string spheres;     ///< the spheres and bonds
  std::string boundaries;  ///< the boundaries; empty when the snapshot had none
};

/// A .pvd collection: one time entry per snapshot, its spheres as part 0 and its boundaries
/// (if any) as part 1, rewritten atomically on each add.
class VtkSeries {
 public:
  VtkSeries(std::string directory, std::string stem);
  /// Writes DIRECTORY/STEM_NNNNNN.vtp (with the extra point fields), and
  /// DIRECTORY/STEM_boundaries_NNNNNN.vtp unless boundaries is empty, and records them at the
  /// given time [s].
  VtkSnapshotFiles add(double time, const System& system, const std::vector<Vec3>& forces,
                       const VtkBoundaries& boundaries = {}, const std::vector<VtkPointField>& fields = {});
  std::size_t size() const { return entries_.size(); }

  /// A snapshot of the collection: its time and file names within the directory.
  struct Entry {
    double time;
    std::string spheres, boundaries;
  };
  const std::vector<Entry>& entries() const { return entries_; }
  /// Continues a collection (a resumed run): the entries it held, the next snapshot numbered after them.
  void restore(std::vector<Entry> entries);

 private:
  void write_collection() const;

  std::string directory_, stem_;
  std::vector<Entry> entries_;
};

}  // namespace tangle
