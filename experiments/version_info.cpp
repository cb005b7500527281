// `rnsim --version`: the versions of rnsim and of the libraries it was compiled against, taken
// from their headers' version macros at build time (yaml-cpp has none: its CMake package's
// version, passed in by experiments/CMakeLists.txt).
#include <H5public.h>
#include <sundials/sundials_config.h>
#include <tinyxml2.h>

#include <Eigen/Core>
#include <sstream>

#include "experiments/cli_util.hpp"
#include "experiments/plan_output.hpp"

#ifndef RNSIM_YAML_CPP_VERSION
#define RNSIM_YAML_CPP_VERSION "unknown"
#endif

namespace rnsim::cli {

std::string versionText() {
  std::ostringstream os;
  os << "rnsim " << rnsimVersion() << " (git " << rnsimGitRevision() << ")\n"
     << "SUNDIALS " << SUNDIALS_VERSION << "\n"
     << "HDF5 " << H5_VERS_MAJOR << "." << H5_VERS_MINOR << "." << H5_VERS_RELEASE << "\n"
     << "Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << "\n"
     << "tinyxml2 " << TINYXML2_MAJOR_VERSION << "." << TINYXML2_MINOR_VERSION << "." << TINYXML2_PATCH_VERSION
     << "\n"
     << "yaml-cpp " << RNSIM_YAML_CPP_VERSION << "\n";
  return os.str();
}

}  // namespace rnsim::cli
