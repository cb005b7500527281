# The Python module `rnsim` (docs/python.md): the package python/rnsim/ (pure Python) and its
# extension rnsim/_rnsim (rnsim_py.cpp, pybind11) over the same libraries as the CLI. In the
# build tree: PYTHONPATH=build/python /usr/bin/python3 -c 'import rnsim'. Installed into
# PREFIX/${RNSIM_PYTHON_INSTALL_DIR}.
set(RNSIM_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package rnsim, relative to the prefix")

# the static libraries the module links go into a shared object: position-independent code
# (only these; the CLI, tests and benchmarks are unchanged)
set_target_properties(rnsim_engine rnsim_urdf rnsim_integrators rnsim_planning rnsim_io rnsim_cli
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(_rnsim MODULE rnsim_py.cpp)
target_link_libraries(_rnsim PRIVATE rnsim_cli rnsim_warnings)
set_target_properties(_rnsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/rnsim")

# the package's Python files beside the extension, so that build/python is importable
set(RNSIM_PYTHON_FILES __init__.py)
foreach(_f IN LISTS RNSIM_PYTHON_FILES)
  configure_file(rnsim/${_f} "${CMAKE_CURRENT_BINARY_DIR}/rnsim/${_f}" COPYONLY)
  install(FILES rnsim/${_f} DESTINATION "${RNSIM_PYTHON_INSTALL_DIR}/rnsim")
endforeach()
install(TARGETS _rnsim LIBRARY DESTINATION "${RNSIM_PYTHON_INSTALL_DIR}/rnsim")
# a shared build (-DBUILD_SHARED_LIBS=ON): the installed module finds PREFIX/lib from its own place
get_target_property(_rnsim_lib_type rnsim_engine TYPE)
if(_rnsim_lib_type STREQUAL "SHARED_LIBRARY")
  include(GNUInstallDirs)
  file(RELATIVE_PATH _py_to_lib "/p/${RNSIM_PYTHON_INSTALL_DIR}/rnsim" "/p/${CMAKE_INSTALL_LIBDIR}")
  set_target_properties(_rnsim PROPERTIES INSTALL_RPATH "$ORIGIN/${_py_to_lib}")
endif()
