# rnsim_io: the one HDF5 layer (no other target calls HDF5). HDF5::HDF5 comes from the top-level
# find_package(HDF5 REQUIRED COMPONENTS C) (CMake >= 3.19 FindHDF5 defines the imported target).
add_library(rnsim_io
  h5.cpp
  temp_files.cpp
)
add_library(rnsim::io ALIAS rnsim_io)
target_include_directories(rnsim_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(rnsim_io
  PUBLIC HDF5::HDF5 rnsim_options
  PRIVATE rnsim_warnings
)
target_compile_features(rnsim_io PUBLIC cxx_std_17)
