# Benchmarks, each against a baseline in the same binary; how to run them and the numbers
# measured: bench/README.md.
find_package(benchmark REQUIRED)

# bench_planner: right-hand side and whole-plan cost of the reactionless planner, per integrator
add_executable(bench_planner bench_planner.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp)
target_include_directories(bench_planner PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_planner PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_planner PRIVATE rnsim_cli rnsim_warnings)

# bench_plan_file: writing the paper plan's HDF5 file, against the plan's own computation
add_executable(bench_plan_file bench_plan_file.cpp)
target_include_directories(bench_plan_file PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_plan_file PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_plan_file PRIVATE rnsim_cli rnsim_warnings)

# bench_threads: CPU per unit of work on two threads at once against alone (compute, memory, the
# planner's RHS, whole plans sampled and summary-only): is a second busy core free on this machine?
add_executable(bench_threads bench_threads.cpp)
target_include_directories(bench_threads PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_threads PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_threads PRIVATE rnsim_cli rnsim_warnings Threads::Threads)

# bench_model_lines: which of the Model's arrays share cache lines with a planning thread's
# workspaces, and CPU time per RHS evaluation in pairs with the Model shared, copied, or isolated
# on lines of its own (glibc only: it replaces malloc to see where blocks go)
add_executable(bench_model_lines bench_model_lines.cpp)
target_include_directories(bench_model_lines PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_model_lines PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_model_lines PRIVATE rnsim::planning rnsim::engine rnsim::urdf rnsim_warnings Threads::Threads)

# bench_sweep: the sweep machinery (checks, scheduling, journal, table) against the plans themselves
add_executable(bench_sweep bench_sweep.cpp)
target_include_directories(bench_sweep PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_sweep PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_sweep PRIVATE rnsim_cli rnsim_warnings)

# bench_stiff: closed-loop simulation with rising PD stiffness, Adams vs BDF (dense, KLU)
add_executable(bench_stiff bench_stiff.cpp)
target_include_directories(bench_stiff PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_stiff PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_stiff PRIVATE rnsim_cli rnsim_warnings)

# bench_stiff_scaling: the stiff simulation (kp 1e4, kd 200, 10 s) on K = 4..32 seven-joint arms
add_executable(bench_stiff_scaling bench_stiff_scaling.cpp ${PROJECT_SOURCE_DIR}/tests/support/many_arms.cpp)
target_include_directories(bench_stiff_scaling PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_stiff_scaling PRIVATE rnsim_cli rnsim_warnings)

# bench_model_loading: URDF loading against the chain length (linear?), tinyxml2 alone as baseline
add_executable(bench_model_loading bench_model_loading.cpp)
target_include_directories(bench_model_loading PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_model_loading PRIVATE rnsim::urdf tinyxml2::tinyxml2 rnsim_warnings)

# bench_accuracy: work-precision sweep of the integrators, planner ODE and torque-level
# simulation (not a test: about 30 s)
add_executable(bench_accuracy bench_accuracy.cpp)
if(TARGET rnsim_test_support)
  target_link_libraries(bench_accuracy PRIVATE rnsim_test_support)
else()
  # tests not configured: build the replay support (tests/support) here; it needs no gtest
  target_sources(bench_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/replay.cpp
                 ${PROJECT_SOURCE_DIR}/tests/support/problems.cpp)
endif()
target_include_directories(bench_accuracy PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_accuracy PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_accuracy PRIVATE rnsim_cli rnsim_warnings)

if(NOT RNSIM_WITH_MUJOCO_ORACLE)
  message(WARNING "bench_coupling needs MuJoCo (its baseline): not built")
  return()
endif()

# the MuJoCo loader (tests/support/mujoco_oracle) for a benchmark that compares with MuJoCo
function(rnsim_bench_use_mujoco target)
  if(TARGET rnsim_mujoco_oracle)
    target_link_libraries(${target} PRIVATE rnsim_mujoco_oracle)
  else()
    # tests not configured: build it here
    target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/mujoco_oracle.cpp)
    target_link_libraries(${target} PRIVATE mujoco::mujoco tinyxml2::tinyxml2)
  endif()
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

# bench_coupling: rnsim coupling / mass matrix against MuJoCo's mass matrix, same binary
add_executable(bench_coupling bench_coupling.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp)
rnsim_bench_use_mujoco(bench_coupling)
target_compile_definitions(bench_coupling PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_coupling PRIVATE rnsim::engine benchmark::benchmark rnsim_warnings)

# zero heap allocation per evaluation, counted with operator new and malloc: fast mode, no timing
if(RNSIM_BUILD_TESTS)
  add_test(NAME bench_coupling_no_allocation COMMAND bench_coupling --rnsim_check_allocations)
endif()

# bench_shooting: the shooting method (planning/shooting.hpp) on the paper model
add_executable(bench_shooting bench_shooting.cpp)
target_include_directories(bench_shooting PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_shooting PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_shooting PRIVATE rnsim_cli rnsim_warnings)

# bench_dynamics_scaling: forward dynamics, CRBA + Cholesky vs articulated-body vs MuJoCo's
# mj_forward, K = 1..64 seven-joint arms
add_executable(bench_dynamics_scaling bench_dynamics_scaling.cpp ${PROJECT_SOURCE_DIR}/tests/support/many_arms.cpp)
rnsim_bench_use_mujoco(bench_dynamics_scaling)
target_link_libraries(bench_dynamics_scaling PRIVATE rnsim::engine rnsim::urdf rnsim_warnings)

# bench_shooting_adjoint: the shooting's end-point Jacobian by forward sensitivities and by adjoints
add_executable(bench_shooting_adjoint bench_shooting_adjoint.cpp)
target_include_directories(bench_shooting_adjoint PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_shooting_adjoint PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_shooting_adjoint PRIVATE rnsim_cli rnsim_warnings)

# bench_line: one right-hand side of the straight-line Cartesian law against the RNS law's
add_executable(bench_line bench_line.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp)
target_include_directories(bench_line PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_line PRIVATE RNSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_line PRIVATE rnsim_cli rnsim_warnings)
