#pragma once
// VTK XML PolyData (.vtp) snapshots of the spheres (points with radius, particle id,
// velocity, force) and of the bonds (lines), plus a .pvd collection that ParaView opens
// as a time series.
#include <string>
#include <vector>

#include "src/core/state.hpp"

namespace tangle {

/// Writes one snapshot. forces may be empty (then zeros are written). Throws InvariantError
/// on a non-finite value instead of writing it.
void write_vtp(const std::string& path, const System& system, const std::vector<Vec3>& forces);

/// A .pvd collection: one (time, file) entry per snapshot, rewritten atomically on each add.
class VtkSeries {
 public:
  VtkSeries(std::string directory, std::string stem);
  /// Writes DIRECTORY/STEM_NNNNNN.vtp and records it at the given time.
  std::string add(double time, const System& system, const std::vector<Vec3>& forces);
  std::size_t size() const { return entries_.size(); }

 private:
  std::string directory_, stem_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace tangle
