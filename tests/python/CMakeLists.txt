# The Python binding's tests (pytest, python3-pytest), one ctest test per file, run by Debian's
# /usr/bin/python3 on the build tree's module (PYTHONPATH=build/python) against the build's
# rnsim binary.
set(_rnsim_py_env PYTHONPATH=${PROJECT_BINARY_DIR}/python RNSIM_BINARY=$<TARGET_FILE:rnsim>
                  RNSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR} PYTHONDONTWRITEBYTECODE=1)
foreach(_t inspect plan errors threads roundtrip warnings)
  add_test(NAME python_${_t}
           COMMAND ${CMAKE_COMMAND} -E env ${_rnsim_py_env}
                   /usr/bin/python3 -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py)
  set_tests_properties(python_${_t} PROPERTIES LABELS python TIMEOUT 600)
endforeach()

# examples/python/: each script run as a user runs it, writing into a fresh directory
foreach(_e plan_and_plot batch_threads)
  add_test(NAME python_example_${_e}
           COMMAND ${CMAKE_COMMAND} -E env ${_rnsim_py_env} MPLBACKEND=Agg
                   /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/python/${_e}.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/example_${_e})
  set_tests_properties(python_example_${_e} PROPERTIES LABELS python TIMEOUT 600)
endforeach()
