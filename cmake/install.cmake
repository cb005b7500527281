# `cmake --install BUILD --prefix PREFIX`: the rnsim binary, the libraries with their public
# headers, a CMake package (find_package(rnsim 0.2): rnsim::engine, rnsim::urdf,
# rnsim::integrators, rnsim::planning), rnsim.pc for pkg-config, and share/rnsim (models, example
# configs, report scripts). Relocatable: the package files locate the prefix from their own place.
# What is public and why: docs/install.md. Included last by the top-level CMakeLists.txt, so it
# only adds install rules and properties to targets defined elsewhere.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(RNSIM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/rnsim")
set(RNSIM_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/rnsim")

# ---- the public headers: the API a caller of the planner and the simulation needs, and what
# those headers include. Not listed, so not installed: planning/shooting_problem.hpp and
# base_summary.hpp (the planner's internals), engine/yaml_key.hpp (yaml-cpp), file_kind.hpp and
# utf8.hpp (the parsers' helpers), and the SUNDIALS glue of integrators/ (sundials_*.hpp,
# serial_kernels.hpp, callback_guard.hpp), which is what includes SUNDIALS headers: no installed
# header does. tests/install/consumer_test.sh fails when an installed header includes one not
# listed here.
set(RNSIM_PUBLIC_HEADERS
  engine/compose.hpp engine/crba.hpp engine/dynamics.hpp engine/error.hpp
  engine/free_floating_ode.hpp engine/kinematics.hpp engine/model.hpp engine/momentum.hpp
  engine/no_malloc.hpp engine/reactionless_ode.hpp engine/rns.hpp engine/spatial.hpp
  engine/trajectory.hpp engine/urdf.hpp engine/workspace.hpp
  integrators/integrator.hpp integrators/ode_problem.hpp integrators/dae_problem.hpp
  integrators/cvode_integrator.hpp integrators/fd_jacobian.hpp integrators/ida_integrator.hpp
  integrators/fixed_step_integrator.hpp integrators/wall_budget.hpp
  integrators/sensitivity_integrator.hpp
  planning/planner.hpp planning/simulation.hpp planning/options.hpp planning/shooting.hpp
  planning/stop_reason.hpp
)
foreach(_h IN LISTS RNSIM_PUBLIC_HEADERS)
  get_filename_component(_dir "${_h}" DIRECTORY)
  install(FILES "${PROJECT_SOURCE_DIR}/${_h}" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/rnsim/${_dir}")
endforeach()

# ---- the libraries, exported as rnsim::<name>. rnsim::options carries the build-wide
# definitions the headers compile with (RNSIM_CHECK_MALLOC); rnsim::warnings is exported only
# because static libraries list their private dependencies (link-only, no flags reach a caller).
# Both are internal: link rnsim::planning, rnsim::urdf, rnsim::integrators or rnsim::engine ----
set_target_properties(rnsim_engine PROPERTIES EXPORT_NAME engine)
set_target_properties(rnsim_urdf PROPERTIES EXPORT_NAME urdf)
set_target_properties(rnsim_integrators PROPERTIES EXPORT_NAME integrators)
set_target_properties(rnsim_planning PROPERTIES EXPORT_NAME planning)
set_target_properties(rnsim_options PROPERTIES EXPORT_NAME options)
set_target_properties(rnsim_warnings PROPERTIES EXPORT_NAME warnings)
set(RNSIM_EXPORTED_LIBRARIES rnsim_engine rnsim_urdf rnsim_integrators rnsim_planning)

get_target_property(RNSIM_LIBRARY_TYPE rnsim_engine TYPE)
if(RNSIM_LIBRARY_TYPE STREQUAL "SHARED_LIBRARY")
  set(RNSIM_SHARED ON)
  # the installed libraries find each other, and the binary finds them, wherever the prefix is
  set_target_properties(${RNSIM_EXPORTED_LIBRARIES} rnsim_io PROPERTIES INSTALL_RPATH "$ORIGIN")
  file(RELATIVE_PATH _bin_to_lib "/p/${CMAKE_INSTALL_BINDIR}" "/p/${CMAKE_INSTALL_LIBDIR}")
  set_target_properties(rnsim PROPERTIES INSTALL_RPATH "$ORIGIN/${_bin_to_lib}")
  # the HDF5 layer is a library the binary needs at run time; it is no public API (no headers)
  install(TARGETS rnsim_io LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  # only rnsim's own names are exported (cmake/rnsim_exports.map): not the std:: and Eigen::
  # template code each library instantiates; what a user should not call is in rnsim::detail
  foreach(_lib IN LISTS RNSIM_EXPORTED_LIBRARIES ITEMS rnsim_io)
    target_link_options(${_lib} PRIVATE "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/rnsim_exports.map")
    set_property(TARGET ${_lib} APPEND PROPERTY LINK_DEPENDS "${PROJECT_SOURCE_DIR}/cmake/rnsim_exports.map")
  endforeach()
else()
  set(RNSIM_SHARED OFF)
endif()

install(TARGETS ${RNSIM_EXPORTED_LIBRARIES} rnsim_options rnsim_warnings
  EXPORT rnsimTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/rnsim")
install(EXPORT rnsimTargets NAMESPACE rnsim:: DESTINATION "${RNSIM_INSTALL_CMAKEDIR}")
install(TARGETS rnsim RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

# ---- the CMake package: config (dependencies by find_dependency, rnsim_DATA_DIR,
# rnsim_MODELS_DIR) and version file. 0.x: a minor version may change the API, so 0.2 accepts
# 0.2.* only ----
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/rnsimConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/cmake/rnsimConfig.cmake"
  INSTALL_DESTINATION "${RNSIM_INSTALL_CMAKEDIR}"
  PATH_VARS RNSIM_INSTALL_DATADIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/cmake/rnsimConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/cmake/rnsimConfig.cmake"
              "${PROJECT_BINARY_DIR}/cmake/rnsimConfigVersion.cmake"
        DESTINATION "${RNSIM_INSTALL_CMAKEDIR}")

# ---- pkg-config: rnsim.pc, its prefix found from the file's own directory (${pcfiledir}).
# Libs name every library a static link needs (SUNDIALS and KLU have no .pc on Debian); with
# shared libraries the dependencies go to Libs.private / Requires.private ----
function(rnsim_link_flags out)
  set(_flags "")
  foreach(_item IN LISTS ARGN)
    if(TARGET "${_item}")
      get_target_property(_loc "${_item}" IMPORTED_LOCATION_NONE)
      if(NOT _loc)
        get_target_property(_loc "${_item}" IMPORTED_LOCATION)
      endif()
      get_target_property(_deps "${_item}" INTERFACE_LINK_LIBRARIES)
      set(_paths "")
      if(_loc)
        list(APPEND _paths "${_loc}")
      endif()
      if(_deps)
        list(APPEND _paths ${_deps})
      endif()
    else()
      set(_paths "${_item}")
    endif()
    foreach(_p IN LISTS _paths)
      if(_p MATCHES "/lib([^/]+)\\.(so|a)[.0-9]*$")
        list(APPEND _flags "-l${CMAKE_MATCH_1}")
      endif()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES _flags)
  list(JOIN _flags " " _flags)
  set(${out} "${_flags}" PARENT_SCOPE)
endfunction()
get_target_property(_integrator_deps rnsim_integrators LINK_LIBRARIES)
list(FILTER _integrator_deps INCLUDE REGEX "^SUNDIALS::")
rnsim_link_flags(RNSIM_PC_SUNDIALS_LIBS ${_integrator_deps})
set(RNSIM_PC_LIBS "-L\${libdir} -lrnsim_planning -lrnsim_integrators -lrnsim_urdf -lrnsim_engine")
get_target_property(_option_defs rnsim_options INTERFACE_COMPILE_DEFINITIONS)
set(RNSIM_PC_CFLAGS "-I\${includedir}/rnsim")
if(_option_defs)
  foreach(_d IN LISTS _option_defs)
    string(APPEND RNSIM_PC_CFLAGS " -D${_d}")
  endforeach()
endif()
if(RNSIM_SHARED)
  set(RNSIM_PC_REQUIRES "eigen3")
  set(RNSIM_PC_REQUIRES_PRIVATE "tinyxml2 yaml-cpp")
  set(RNSIM_PC_LIBS_PRIVATE "${RNSIM_PC_SUNDIALS_LIBS}")
else()
  set(RNSIM_PC_REQUIRES "eigen3 tinyxml2 yaml-cpp")
  set(RNSIM_PC_REQUIRES_PRIVATE "")
  string(APPEND RNSIM_PC_LIBS " ${RNSIM_PC_SUNDIALS_LIBS}")
  set(RNSIM_PC_LIBS_PRIVATE "")
endif()
file(RELATIVE_PATH RNSIM_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
string(REGEX REPLACE "/$" "" RNSIM_PC_TO_PREFIX "${RNSIM_PC_TO_PREFIX}")
configure_file("${PROJECT_SOURCE_DIR}/cmake/rnsim.pc.in" "${PROJECT_BINARY_DIR}/cmake/rnsim.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/cmake/rnsim.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

# ---- share/rnsim: the shipped models (with their README and example configs), the sweep files
# (under experiments/sweeps/, so their model paths ../../models/... still resolve) and the
# scripts a user runs on result files (figures and reports; they import rnsim_h5script.py from
# their own folder) ----
install(DIRECTORY "${PROJECT_SOURCE_DIR}/models/" DESTINATION "${RNSIM_INSTALL_DATADIR}/models")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/experiments/sweeps/"
        DESTINATION "${RNSIM_INSTALL_DATADIR}/experiments/sweeps" FILES_MATCHING PATTERN "*.yaml")
install(PROGRAMS "${PROJECT_SOURCE_DIR}/scripts/plot_run.py" "${PROJECT_SOURCE_DIR}/scripts/sweep_report.py"
                 "${PROJECT_SOURCE_DIR}/scripts/tf_rtol_table.py"
        DESTINATION "${RNSIM_INSTALL_DATADIR}/scripts")
install(FILES "${PROJECT_SOURCE_DIR}/scripts/rnsim_h5script.py" DESTINATION "${RNSIM_INSTALL_DATADIR}/scripts")
