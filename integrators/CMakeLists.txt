# rnsim_integrators: the Integrator interface, CVODE (dense and KLU), fixed-step RK4 / Euler, and
# IDA (dense) for differential-algebraic problems.
# SUNDIALS, Eigen and rnsim_warnings come from the top-level CMakeLists.txt.
add_library(rnsim_integrators
  integrator.cpp
  cvode_integrator.cpp
  sensitivity_integrator.cpp
  adjoint_integrator.cpp
  fd_jacobian.cpp
  fixed_step_integrator.cpp
  ida_integrator.cpp
  serial_kernels.cpp
  sundials_common.cpp
)
add_library(rnsim::integrators ALIAS rnsim_integrators)

# code includes "integrators/integrator.hpp" and "engine/error.hpp"
target_include_directories(rnsim_integrators PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(rnsim_integrators PUBLIC cxx_std_17)

target_link_libraries(rnsim_integrators
  PUBLIC
    Eigen3::Eigen
    rnsim_options
    SUNDIALS::cvodes_shared
    SUNDIALS::ida_shared
    SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared
    SUNDIALS::sunlinsoldense_shared
    SUNDIALS::sunmatrixsparse_shared
    SUNDIALS::sunlinsolklu_shared
    SUNDIALS::KLU
  PRIVATE
    rnsim_warnings
)
