# found by tests/fuzz (seed 1, mutant 407): a locked joint named by a list; yaml-cpp threw TypedBadConversion
model: ../../models/paper_dual6dof.urdf
q0: [0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4]
qf: [0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6]
locked: {arm_a_joint1: 0.1, [x]: [arm_b_joint1]}
