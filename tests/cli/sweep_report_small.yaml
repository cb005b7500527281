# A small sweep for tests/scripts/sweep_report_test.py (ctest sweep_report_py): 8 seeded start/goal
# pairs close together (goal_tol 0.08, so that some cases reach their goal and some do not), each
# planned as the paper's single segment and as Extended RNS, per arm and combined: 32 cases,
# well under a second.
base:
  model: ../../models/paper_dual6dof.urdf
  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  qf: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  tf: 10
  coupling: angular
  goal_tol: 0.08
vary:
  max_segments: [1, 20]
  rns: [per-arm, combined]
  q0: {uniform: {around: mid, half_width: 0.3}}
  qf: {uniform: {around: q0, half_width: 0.1}}
count: 8
seed: 5
