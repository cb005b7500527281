# Segment length and tolerance: 20 seeded goals (+-0.5 rad around the paper's start) planned with
# Extended RNS at five segment lengths tf and four relative tolerances rtol (400 cases). Since the
# path does not depend on tf (the quartic profile only times it), the goal error at the end must
# not either, to the integration's accuracy; rtol trades that accuracy for RHS evaluations.
#   rnsim sweep experiments/sweeps/tf_rtol.yaml --out out/tf_rtol.h5
#   scripts/tf_rtol_table.py out/tf_rtol.h5
base:
  model: ../../models/paper_dual6dof.urdf
  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]
  max_segments: 20
  rns: per-arm
vary:
  tf: [1, 2, 5, 10, 20]
  rtol: {logspace: [1e-12, 1e-6, 4]}
  qf: {uniform: {around: q0, half_width: 0.5}}
count: 20
seed: 7
