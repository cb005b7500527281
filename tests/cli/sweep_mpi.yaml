# The sweep of tests/scripts/sweep_mpi_test.py (ctest sweep_mpi): 50 seeded start/goal pairs on the
# paper's dual-arm model, each planned as the paper's single segment and as Extended RNS (up to 20
# segments; the cases differ in cost by about 10x), per arm and combined: 200 cases, about 1.5 s
# on 2 cores.
base:
  model: ../../models/paper_dual6dof.urdf
  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  qf: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  tf: 10
  coupling: angular
vary:
  max_segments: [1, 20]
  rns: [per-arm, combined]
  q0: {uniform: {around: mid, half_width: 1.0}}
  qf: {uniform: {around: mid, half_width: 1.0}}
count: 50
seed: 7
