# a top-level key that is a mapping; yaml-cpp threw TypedBadConversion
model: ../../models/paper_dual6dof.urdf
q0: [0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4]
qf: [0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6]
{tf: 1}: 2
