# Example experiment configuration: an Extended RNS plan for the paper's dual-arm model.
# Keys are the experiment's long command-line option names with '_' for '-'; values are in
# radians and seconds. Relative paths are relative to this file's directory (so the file works
# from any working directory). See models/README.md.
#
# Joint order (12): arm_a_joint1..6, arm_b_joint1..6 (depth first, as in the URDF).
# q0 -> qf moves every joint by 0.3-1.0 rad (an arbitrary goal: Extended RNS stalls short of
# it, see docs/results.md); scripts/paper_experiment.sh also builds a reachable goal from q0.

model: ../paper_dual6dof.urdf

#     A1   A2   A3   A4    A5    A6   B1   B2   B3   B4    B5    B6
q0: [0.0, 0.3, 0.5, 0.2, -0.3,  0.4, 0.0, 0.3, 0.5, 0.2, -0.3,  0.4]
qf: [0.4, -0.3, 1.2, -0.6, 0.5,  1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6]

tf: 10.0             # duration of one RNS segment [s]
max_segments: 20     # Extended RNS: at most this many segments
goal_tol: 1.0e-6     # stop when max |qf - q| < goal_tol [rad]
rns: per-arm         # one reaction null space per arm (the paper's case 2)
coupling: angular    # null the angular coupling (base attitude); the base still translates (cm level)
integrator: adams    # CVODE Adams-Moulton (the problem is not stiff)
rtol: 1.0e-10
atol: 1.0e-12
sample_dt: 0.05      # output sampling interval [s]
# no out: here: give --out on the command line (an out: here would be written next to this file)
