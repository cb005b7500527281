find_package(GTest REQUIRED)
include(GoogleTest)

# rnsim_add_test(NAME SOURCES... LIBS libs...): one gtest executable, tests discovered by CTest
function(rnsim_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} rnsim_test_support GTest::gmock GTest::gtest_main rnsim_warnings)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

add_library(rnsim_test_support STATIC support/fixture.cpp support/many_arms.cpp support/problems.cpp support/replay.cpp)
target_include_directories(rnsim_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rnsim_test_support PUBLIC RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RNSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(rnsim_test_support PUBLIC rnsim::engine rnsim::urdf GTest::gmock)

# ---- engine: unit, finite differences, cross-checks ----
rnsim_add_test(urdf_test unit/urdf_test.cpp LIBS rnsim::engine)
# model composition (engine/compose.hpp); its plans run through the planning library
rnsim_add_test(compose_test unit/compose_test.cpp LIBS rnsim::engine rnsim::urdf rnsim::planning)
rnsim_add_test(kinematics_fd_test fd/kinematics_fd_test.cpp LIBS rnsim::engine)
rnsim_add_test(momentum_crosscheck_test crosscheck/momentum_crosscheck_test.cpp LIBS rnsim::engine)
rnsim_add_test(rns_test unit/rns_test.cpp LIBS rnsim::engine)
rnsim_add_test(model_edit_test unit/model_edit_test.cpp LIBS rnsim::engine)
rnsim_add_test(spatial_test unit/spatial_test.cpp LIBS rnsim::engine)
rnsim_add_test(reactionless_ode_test unit/reactionless_ode_test.cpp LIBS rnsim::engine)
# dynamics_test, h5_test and integrators_test count operator new and malloc
# (support/alloc_counter.cpp, linked into the executable: no other replacement in the binary)
rnsim_add_test(dynamics_test unit/dynamics_test.cpp support/alloc_counter.cpp
               LIBS rnsim::engine rnsim::integrators)
# the structured Jacobian of the torque-level simulation against central differences
rnsim_add_test(free_floating_jacobian_test fd/free_floating_jacobian_test.cpp support/alloc_counter.cpp
               LIBS rnsim::engine)

# ---- planner: invariants along integrated runs ----
rnsim_add_test(reactionless_plan_test invariants/reactionless_plan_test.cpp LIBS rnsim_cli)
rnsim_add_test(simulate_test invariants/simulate_test.cpp LIBS rnsim_cli)
# the option table of plan and simulate (planning/options.hpp)
rnsim_add_test(options_test unit/options_test.cpp LIBS rnsim::planning rnsim::urdf)
rnsim_add_test(plan_events_test invariants/plan_events_test.cpp LIBS rnsim_cli)
# the shooting method: CVODES sensitivities, exact reactionless goals, honest reports
rnsim_add_test(shooting_test invariants/shooting_test.cpp LIBS rnsim_cli)
# its step rule (the radius, the scaled trust region) and the joint limits along the solved path
rnsim_add_test(shooting_steps_test invariants/shooting_steps_test.cpp LIBS rnsim_cli)
# Cartesian goals along the straight line (cartesian_path line): the path, the event, the shooting finish
rnsim_add_test(line_test invariants/line_test.cpp support/alloc_counter.cpp LIBS rnsim_cli)
# the least-reaction finish (allow_reaction): goal reached, rotation by independent replay, simulate follows
rnsim_add_test(allow_reaction_test invariants/allow_reaction_test.cpp LIBS rnsim_cli)
# its least-rotation path (finish optimal): gradient, drive, cost against the integrated segment
rnsim_add_test(finish_test invariants/finish_test.cpp support/alloc_counter.cpp LIBS rnsim_cli)
# its sensitivity right-hand side: analytic d theta'/d theta per projection branch, fused kernels
rnsim_add_test(shooting_sensitivity_test invariants/shooting_sensitivity_test.cpp support/alloc_counter.cpp
               LIBS rnsim_cli)
# locked and mimic joints, user-defined RNS blocks, tf auto, the limit-avoiding term
rnsim_add_test(joint_sets_test invariants/joint_sets_test.cpp LIBS rnsim::planning rnsim::urdf)
rnsim_add_test(streamed_files_test invariants/streamed_files_test.cpp LIBS rnsim_cli)
rnsim_add_test(model_in_files_test invariants/model_in_files_test.cpp support/alloc_counter.cpp LIBS rnsim_cli)
rnsim_add_test(damaged_plan_test invariants/damaged_plan_test.cpp LIBS rnsim_cli)  # simulate given damaged plans
rnsim_add_test(full_disk_test invariants/full_disk_test.cpp LIBS rnsim_cli)  # write failures: one line, nothing left
rnsim_add_test(sweep_test invariants/sweep_test.cpp LIBS rnsim_cli)  # rnsim sweep: expansion, validation, rows, file

# ---- bad input: the fuzz driver (tests/fuzz/fuzz_inputs.cpp: mutants of every shipped URDF,
# composition and plan file through the CLI's calls; a crash, hang or exception outside rnsim's
# input errors fails it; scripts/fuzz.sh for longer runs) and the corpus of what it found ----
add_library(rnsim_fuzz_support STATIC fuzz/cli_inputs.cpp)
target_include_directories(rnsim_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rnsim_fuzz_support PUBLIC rnsim_cli PRIVATE rnsim_warnings)
add_executable(rnsim_fuzz_inputs fuzz/fuzz_inputs.cpp)
target_link_libraries(rnsim_fuzz_inputs PRIVATE rnsim_fuzz_support rnsim_warnings)
add_test(NAME fuzz_inputs_60s
         COMMAND rnsim_fuzz_inputs --root ${PROJECT_SOURCE_DIR} --seconds 60 --seed 1
                 --findings ${PROJECT_BINARY_DIR}/fuzz-findings)
set_tests_properties(fuzz_inputs_60s PROPERTIES LABELS fuzz TIMEOUT 300)
# every file of tests/bad_input/ refused with its error class and message (tests/bad_input/cases.txt)
rnsim_add_test(bad_input_test unit/bad_input_test.cpp LIBS rnsim_fuzz_support)

# ---- the command line, as a user runs it ----
rnsim_add_test(cli_test cli/cli_test.cpp LIBS rnsim::io nlohmann_json::nlohmann_json)
add_dependencies(cli_test rnsim)
# outputs that are inputs, --force, signals at random moments, --version, config paths
rnsim_add_test(cli_safety_test cli/cli_safety_test.cpp LIBS rnsim::io rnsim::integrators tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
add_dependencies(cli_safety_test rnsim)
# docs/cli.md is generated from the option tables (`rnsim help-options --markdown`): this fails,
# showing the difference, when it is out of date
add_test(NAME cli_docs_up_to_date
         COMMAND sh -c "\"$1\" help-options --markdown | diff -u \"$2\" -" sh $<TARGET_FILE:rnsim>
                 ${PROJECT_SOURCE_DIR}/docs/cli.md)

# ---- io, integrators ----
rnsim_add_test(h5_test unit/h5_test.cpp support/alloc_counter.cpp LIBS rnsim::io)
rnsim_add_test(integrators_test unit/integrators_test.cpp support/alloc_counter.cpp
               LIBS rnsim::integrators)
rnsim_add_test(serial_kernels_test unit/serial_kernels_test.cpp LIBS rnsim::integrators)

# ---- oracle: MuJoCo (Debian libmujoco-dev 2.2.2) as independent code ----
if(RNSIM_WITH_MUJOCO_ORACLE)
  add_library(rnsim_mujoco_oracle STATIC support/mujoco_oracle.cpp)
  target_include_directories(rnsim_mujoco_oracle PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(rnsim_mujoco_oracle PUBLIC rnsim::engine rnsim::urdf mujoco::mujoco
                        PRIVATE tinyxml2::tinyxml2 rnsim_warnings)
  rnsim_add_test(mujoco_mass_matrix_test oracle/mujoco_mass_matrix_test.cpp LIBS rnsim_mujoco_oracle)
  rnsim_add_test(mujoco_replay_test oracle/mujoco_replay_test.cpp LIBS rnsim_mujoco_oracle rnsim_cli)
  rnsim_add_test(mujoco_dynamics_test oracle/mujoco_dynamics_test.cpp LIBS rnsim_mujoco_oracle)
endif()

# ---- an independent reading of the model files (Python + numpy, no rnsim code) ----
add_test(NAME check_models_py COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_models.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# ---- scripts/plot_run.py (figures of any plan or simulation file) on files rnsim writes here ----
add_test(NAME plot_run_py
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/plot_run_test.py
                 $<TARGET_FILE:rnsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(plot_run_py PROPERTIES TIMEOUT 300)
# the strings of a plan file of UTF-8 joint names as h5py reads them (docs/hdf5-layout.md, Strings)
add_test(NAME h5py_strings_py
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/h5py_strings_test.py $<TARGET_FILE:rnsim>)
set_tests_properties(h5py_strings_py PROPERTIES TIMEOUT 300)
# scripts/sweep_report.py (figures and summary.md of a sweep results file) on a small sweep run here
add_test(NAME sweep_report_py
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/sweep_report_test.py
                 $<TARGET_FILE:rnsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_report_py PROPERTIES TIMEOUT 300)
# the shipped tf/rtol sweep: a plan's end does not depend on tf; scripts/tf_rtol_table.py on it
add_test(NAME tf_rtol_py
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/tf_rtol_test.py
                 $<TARGET_FILE:rnsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(tf_rtol_py PROPERTIES TIMEOUT 300)
# `mpirun -np 2 rnsim sweep` against the threaded run (tables equal bit for bit, both ranks ran
# cases), resumed after a rank is killed, bad input under mpirun (experiments/sweep_mpi.hpp).
# OpenMPI refuses root without the two variables: set here for this test only (CI runs as root)
if(RNSIM_MPI AND MPIEXEC_EXECUTABLE AND EXISTS "${MPIEXEC_EXECUTABLE}")
  add_test(NAME sweep_mpi
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/sweep_mpi_test.py
                   $<TARGET_FILE:rnsim> ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_mpi PROPERTIES TIMEOUT 300
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()

# ---- scripts/stress.sh --quick: long plans streamed (peak memory within 1.5x + 20 MB at 10x the
# samples), oversized runs refused, a crawling simulation ended by its wall-clock budget, a full
# tmpfs (where mounting is allowed) ----
add_test(NAME stress_quick COMMAND ${PROJECT_SOURCE_DIR}/scripts/stress.sh --quick $<TARGET_FILE:rnsim>)
set_tests_properties(stress_quick PROPERTIES TIMEOUT 300)

# ---- the install: cmake --install into a moved prefix, examples/consumer built against it
# (find_package(rnsim) and pkg-config), its plan equal to the installed rnsim's (docs/install.md) ----
add_subdirectory(install)

# ---- the Python binding (python/, docs/python.md): pytest over `import rnsim` and the examples ----
if(RNSIM_PYTHON)
  add_subdirectory(python)
endif()
