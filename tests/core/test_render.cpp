// Pictures of a small constructed snapshot drawn by the embedded render script.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "src/io/plot.hpp"
#include "src/io/vtk.hpp"

namespace tangle {
namespace {

/// Skips the test when tangle was configured without a python3 that imports matplotlib.
#define SKIP_WITHOUT_MATPLOTLIB()                                                                 \
  if (std::string(TANGLE_PLOT_PYTHON).empty())                                                    \
  GTEST_SKIP() << "no python3 with matplotlib was found when tangle was configured, so no picture " \
                  "can be drawn (install python3-matplotlib and configure again)"

std::string temp_directory(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("tangle_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// Three straight chains of five spheres each [m].
System three_chains() {
  System system;
  system.spheres.resize(15);
  for (int i = 0; i < 15; ++i) {
    system.spheres.x[i] = Vec3(0.01 + 0.002 * (i % 5), 0.01 + 0.005 * (i / 5), 0.002 + 0.001 * (i / 5));
    system.spheres.radius[i] = 0.001;
    system.spheres.particle[i] = i / 5;
  }
  return system;
}

VtkBoundaries floor_and_rod() {
  const VtkBox box{Vec3(0, 0, 0), Vec3(0.03, 0.03, 0.02)};
  VtkBoundaries boundaries;
  boundaries.walls.push_back(clip_plane_to_box(Vec3::Zero(), Vec3(0, 0, 1), box));
  boundaries.walls.push_back(clip_plane_to_box(Vec3(0.015, 0, 0), Vec3(1, 0.2, 0.3), box));
  boundaries.rods.push_back({Vec3(0.02, 0.02, 0), Vec3(0.02, 0.02, 0.02), 0.002});
  return boundaries;
}

/// True when the file starts with the PNG signature and holds more than it.
bool is_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(8, '\0');
  in.read(head.data(), 8);
  return in && head == "\x89PNG\r\n\x1a\n" && std::filesystem::file_size(path) > 1000;
}

TEST(RenderSnapshot, DrawsSpheresWallsAndRods) {
  SKIP_WITHOUT_MATPLOTLIB();
  const std::string dir = temp_directory("render");
  VtkSeries series(dir, "state");
  const VtkSnapshotFiles files = series.add(0, three_chains(), {}, floor_and_rod());
  const std::string png = dir + "/state.png";
  EXPECT_EQ(render_snapshot({files.spheres, files.boundaries, png, "three chains"}), "");
  EXPECT_TRUE(is_png(png));
}

TEST(RenderSnapshot, DrawsASubsetOfSpheresWithoutBoundaries) {
  SKIP_WITHOUT_MATPLOTLIB();
  const std::string dir = temp_directory("render_subset");
  const std::string spheres = dir + "/state.vtp", png = dir + "/state.png";
  write_vtp(spheres, three_chains(), {});
  EXPECT_EQ(render_snapshot({spheres, "", png, "every fourth sphere", 4}), "");
  EXPECT_TRUE(is_png(png));
}

TEST(RenderSnapshot, AnUnreadableSnapshotIsReportedNotThrown) {
  SKIP_WITHOUT_MATPLOTLIB();
  const std::string dir = temp_directory("render_missing");
  const std::string problem = render_snapshot({dir + "/none.vtp", "", dir + "/none.png", "nothing"});
  EXPECT_NE(problem.find("render script failed for " + dir + "/none.vtp"), std::string::npos) << problem;
  EXPECT_FALSE(std::filesystem::exists(dir + "/none.png"));
}

}  // namespace
}  // namespace tangle
