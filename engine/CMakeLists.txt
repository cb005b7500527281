# rnsim_engine: the physics over a constant Model and a Workspace (Eigen only: no SUNDIALS, no
# HDF5, no XML). rnsim_urdf: the URDF parser beside it (tinyxml2), building Models, and the model
# composition (YAML: arm URDFs mounted on a base, composed into one URDF text for the parser).
add_library(rnsim_engine
  model.cpp
  workspace.cpp
  kinematics.cpp
  crba.cpp
  momentum.cpp
  dynamics.cpp
  rns.cpp
  reactionless_ode.cpp
  trajectory.cpp
  free_floating_ode.cpp
)
add_library(rnsim::engine ALIAS rnsim_engine)
target_include_directories(rnsim_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(rnsim_engine PUBLIC Eigen3::Eigen rnsim_options PRIVATE rnsim_warnings)

add_library(rnsim_urdf urdf.cpp compose.cpp)
add_library(rnsim::urdf ALIAS rnsim_urdf)
target_link_libraries(rnsim_urdf PUBLIC rnsim_engine PRIVATE tinyxml2::tinyxml2 yaml-cpp rnsim_warnings)
