# A program of your own over an installed rnsim (docs/install.md):
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-consumer && build-consumer/rnsim_consumer [MODEL.urdf]
cmake_minimum_required(VERSION 3.20)
project(rnsim_consumer LANGUAGES CXX)

find_package(rnsim 0.2 REQUIRED)

add_executable(rnsim_consumer main.cpp)
target_link_libraries(rnsim_consumer PRIVATE rnsim::planning rnsim::urdf)
# the default model: the paper's dual-arm robot as installed under PREFIX/share/rnsim/models
target_compile_definitions(rnsim_consumer PRIVATE
  RNSIM_CONSUMER_MODEL="${rnsim_MODELS_DIR}/paper_dual6dof.urdf")
