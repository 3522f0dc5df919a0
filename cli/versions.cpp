#include "cli/versions.hpp"

#include <cholmod.h>
#include <ceres/version.h>
#include <sundials/sundials_version.h>

#include <Eigen/Core>
#include <string>

namespace tangle {

std::string dependency_versions() {
  int cholmod[3] = {0, 0, 0};
  cholmod_version(cholmod);
  char sundials[64] = "";
  SUNDIALSGetVersion(sundials, sizeof sundials);
  return "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
         std::to_string(EIGEN_MINOR_VERSION) + "\nCHOLMOD " + std::to_string(cholmod[0]) + "." +
         std::to_string(cholmod[1]) + "." + std::to_string(cholmod[2]) + "\nCeres " CERES_VERSION_STRING +
         std::string("\nSUNDIALS ") + sundials + "\n";
}

}  // namespace tangle
