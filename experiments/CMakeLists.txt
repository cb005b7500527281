add_subdirectory(io)

add_library(rnsim_cli STATIC
  cli_util.cpp
  inspect.cpp
  plan_config.cpp
  plan_output.cpp
  simulate.cpp
  summary.cpp
  sweep.cpp
  trajectory_writer.cpp
  version_info.cpp
)
target_include_directories(rnsim_cli PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(rnsim_cli
  PUBLIC rnsim::planning rnsim::urdf rnsim::io nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp tinyxml2::tinyxml2 Threads::Threads rnsim_warnings)
# yaml-cpp's headers have no version macro: `rnsim --version` reports its CMake package's
target_compile_definitions(rnsim_cli PRIVATE RNSIM_VERSION="${PROJECT_VERSION}"
                                             RNSIM_YAML_CPP_VERSION="${yaml-cpp_VERSION}")
# rnsim sweep across MPI ranks (experiments/sweep_mpi.*): RNSIM_HAVE_MPI reaches rnsim_main.cpp
# and the tests through the library
if(RNSIM_MPI)
  target_sources(rnsim_cli PRIVATE sweep_mpi.cpp)
  target_link_libraries(rnsim_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(rnsim_cli PUBLIC RNSIM_HAVE_MPI)
endif()

# the git revision the binaries report (and write into every result file), refreshed at every
# build rather than at configure time, with "-dirty" for uncommitted changes
set(RNSIM_GIT_REVISION_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/git_revision.cpp)
add_custom_target(rnsim_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${RNSIM_GIT_REVISION_SOURCE}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${RNSIM_GIT_REVISION_SOURCE}
  COMMENT "Checking the git revision")
target_sources(rnsim_cli PRIVATE ${RNSIM_GIT_REVISION_SOURCE})
add_dependencies(rnsim_cli rnsim_git_revision)

add_executable(rnsim rnsim_main.cpp)
target_link_libraries(rnsim PRIVATE rnsim_cli CLI11::CLI11 rnsim_warnings)
# the binary at the top of the build tree, where the README's commands expect it
set_target_properties(rnsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
