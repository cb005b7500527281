#pragma once
/// \file no_malloc.hpp
/// NoMallocScope, so that no-allocation is checked by the build, not hoped for: forbids Eigen heap
/// allocation in a hot block when the build defines EIGEN_RUNTIME_NO_MALLOC (CMake option
/// RNSIM_CHECK_MALLOC), so an allocation aborts at its source; restores the previous setting on
/// exit, exceptions included. A no-op otherwise.
#include <Eigen/Core>

namespace rnsim {

struct NoMallocScope {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  NoMallocScope() : was_allowed(Eigen::internal::is_malloc_allowed()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(was_allowed); }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
  bool was_allowed;
#endif
};

}  // namespace rnsim
