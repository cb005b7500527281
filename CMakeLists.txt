cmake_minimum_required(VERSION 3.20)
# C is enabled because find_package(HDF5) test-compiles a C program.
project(rnsim VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RNSIM_BUILD_TESTS "Build the test suite" ON)
option(RNSIM_BUILD_BENCH "Build the benchmarks" ON)
option(RNSIM_CHECK_MALLOC "Abort on Eigen heap allocation inside NoMallocScope" OFF)
option(RNSIM_INIT_NAN "Initialise Eigen matrices with NaN" OFF)
option(RNSIM_WITH_MUJOCO_ORACLE "Build the MuJoCo cross-check tests and benchmark" ON)
option(RNSIM_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/test-sanitize.sh)" OFF)

# ---- dependencies (all Debian 12 packages, see scripts/install-deps.sh) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tinyxml2 REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# ---- MPI (optional): `mpirun -np R rnsim sweep` splits a sweep's cases over ranks
# (experiments/sweep_mpi.*, docs/sweeps.md). Debian's OpenMPI: libopenmpi-dev, openmpi-bin. Only
# the C API is used (the MPI_CXX target is the C library plus the C++ compiler's flags); HDF5 stays
# the serial library, rank 0 is the only writer ----
if(NOT DEFINED RNSIM_MPI OR RNSIM_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only: not OpenMPI's deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
endif()
option(RNSIM_MPI "Build rnsim sweep's MPI ranks (default: on when MPI is found)" ${MPI_CXX_FOUND})
if(RNSIM_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "RNSIM_MPI is ON but MPI (C++) was not found: install libopenmpi-dev, or configure with -DRNSIM_MPI=OFF")
endif()

if(RNSIM_WITH_MUJOCO_ORACLE)
  # required when on: the oracle tests are the independent evidence, they must not vanish
  # silently (Debian's mujocoConfig.cmake needs OpenGL: libgl-dev, libopengl-dev); turn the
  # option off explicitly to build without them
  find_package(mujoco REQUIRED)
  # Debian's mujocoConfig.cmake names include directories (libqhull_r) that exist only when
  # libqhull-dev is installed; drop the missing ones so a partial install still configures.
  get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_mj_inc_ok "")
  foreach(_d IN LISTS _mj_inc)
    if(EXISTS "${_d}")
      list(APPEND _mj_inc_ok "${_d}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc_ok}")
endif()

# ---- sanitizers: every target of the build (libraries, tests, the rnsim binary the CLI tests
# run), so a finding anywhere fails the suite; undefined behaviour aborts rather than printing and
# going on. The allocation-counting tests cannot run this way (tests/support/alloc_counter.cpp
# replaces malloc; scripts/test-sanitize.sh excludes them) ----
if(RNSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(RNSIM_SANITIZE)
endif()

# ---- warnings, as an INTERFACE target ----
add_library(rnsim_warnings INTERFACE)
target_compile_options(rnsim_warnings INTERFACE -Wall -Wextra -Wpedantic)

# ---- build-wide definitions, as one INTERFACE target every rnsim library links PUBLIC: the
# allocation check and NaN initialisation change what Eigen's headers compile to, so they must be
# the same in every file (otherwise NoMallocScope in one library checks nothing and Eigen's inline
# functions differ between translation units) ----
add_library(rnsim_options INTERFACE)
if(RNSIM_CHECK_MALLOC)
  target_compile_definitions(rnsim_options INTERFACE RNSIM_CHECK_MALLOC EIGEN_RUNTIME_NO_MALLOC)
endif()
if(RNSIM_INIT_NAN)
  target_compile_definitions(rnsim_options INTERFACE EIGEN_INITIALIZE_MATRICES_BY_NAN)
endif()

# ---- Python bindings (optional): `import rnsim` (python/, docs/python.md), for Debian's
# /usr/bin/python3 with pybind11-dev; on when both are found ----
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bindings are built for")
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
# (off in sanitizer builds: an instrumented module cannot load into an uninstrumented interpreter)
if(Python3_FOUND AND pybind11_FOUND AND NOT RNSIM_SANITIZE)
  set(_rnsim_python_default ON)
else()
  set(_rnsim_python_default OFF)
endif()
option(RNSIM_PYTHON "Build the Python module rnsim (default: on when pybind11 and Python 3 are found)" ${_rnsim_python_default})
if(RNSIM_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "RNSIM_PYTHON is ON but pybind11 or Python 3 (Development) was not found: install pybind11-dev python3-pybind11 python3-dev, or configure with -DRNSIM_PYTHON=OFF")
  endif()
endif()

# ---- provenance: the git revision is written at build time (experiments/CMakeLists.txt) ----

add_subdirectory(engine)
add_subdirectory(integrators)
add_subdirectory(planning)
add_subdirectory(experiments)
if(RNSIM_PYTHON)
  add_subdirectory(python)
endif()

if(RNSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RNSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- cmake --install: binary, libraries, headers, the rnsim CMake package, rnsim.pc, share/rnsim
# (docs/install.md) ----
include(cmake/install.cmake)
