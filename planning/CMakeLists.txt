# rnsim_planning: the drivers over engine and integrators, values in and out (no files, no HDF5,
# YAML or JSON): the Extended RNS planner (runPlan) and the torque-level simulation
# (runSimulation), and the one table of their options (options.hpp). Every front end (the rnsim CLI, benchmarks, sweeps, bindings) calls it.
add_library(rnsim_planning
  finish.cpp
  options.cpp
  planner.cpp
  shooting.cpp
  simulation.cpp
  stop_reason.cpp
)
add_library(rnsim::planning ALIAS rnsim_planning)
target_include_directories(rnsim_planning PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(rnsim_planning PUBLIC rnsim::engine rnsim::integrators PRIVATE rnsim_warnings)
