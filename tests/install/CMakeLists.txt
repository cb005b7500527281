# The install and its CMake package as a user meets them (consumer_test.sh): install into a
# temporary prefix, move it, build examples/consumer against it from a clean directory, run it.
# Not in sanitizer builds: the installed libraries would need the sanitizer runtime in the
# consumer's link, and that lane checks memory, not packaging.
if(NOT RNSIM_SANITIZE)
  add_test(NAME install_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/consumer_test ${CMAKE_CXX_COMPILER})
  set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 600)
endif()

# The shared-library build (shared_check.sh): a second configure and build of the libraries, the
# binary and the Python module with -DBUILD_SHARED_LIBS=ON in a directory of its own (kept, so a
# later run rebuilds only what changed), the same consumer test on its install, and what the
# libraries export. The longest test (docs/install.md): one build job, beside the others.
if(NOT RNSIM_SANITIZE)
  add_test(NAME install_shared
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shared_check.sh ${CMAKE_CURRENT_BINARY_DIR}/shared_build
                   ${CMAKE_CXX_COMPILER})
  set_tests_properties(install_shared PROPERTIES LABELS "install;shared" TIMEOUT 2400)
endif()
