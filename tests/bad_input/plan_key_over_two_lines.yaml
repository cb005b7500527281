# found by tests/fuzz (seed 1, mutant 1185): a quoted key over several lines, a line break in the message
model: ../../models/paper_dual6dof.urdf
q0: [0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4]
qf: [0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6]
? "q0

  qf"
: 1
