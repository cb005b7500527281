# The sweep of bench/sweep_scaling.sh: 250 of the pairs of experiments/sweeps/paper_random_pairs.yaml
# (the same seed and axes: a sample depends on the seed, its axis and its index only, so these
# are that sweep's first 250 pairs), each planned the four angular-coupling ways: the paper's
# single segment and Extended RNS (20 segments), per arm and combined. 1000 cases, differing in
# cost by about 10x.
base:
  model: ../models/paper_dual6dof.urdf
  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  qf: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  tf: 10
  coupling: angular
vary:
  max_segments: [1, 20]
  rns: [per-arm, combined]
  q0: {uniform: {around: mid, half_width: 1.0}}
  qf: {uniform: {around: mid, half_width: 1.0}}
count: 250
seed: 1
