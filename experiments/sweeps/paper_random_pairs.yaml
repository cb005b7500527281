# 1000 random start/goal pairs on the paper's dual-arm model (seeded: +-1 rad around the middle of
# each joint's range, inside the limits), each planned eight ways: the paper's single RNS segment
# against Extended RNS (up to 20 segments), per-arm (case 2) against combined (case 1) blocks,
# angular coupling (the base does not rotate) against full (neither rotates nor translates).
#   rnsim sweep experiments/sweeps/paper_random_pairs.yaml --out out/paper_random_pairs.h5
base:
  model: ../../models/paper_dual6dof.urdf
  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  qf: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  tf: 10
vary:
  max_segments: [1, 20]
  rns: [per-arm, combined]
  coupling: [angular, full]
  q0: {uniform: {around: mid, half_width: 1.0}}
  qf: {uniform: {around: mid, half_width: 1.0}}
count: 1000
seed: 1
