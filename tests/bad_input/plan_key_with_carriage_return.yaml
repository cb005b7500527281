# found by tests/fuzz (seed 1, mutant 3154): a key with a carriage return, quoted raw into the message
model: ../../models/paper_dual6dof.urdf
q0: [0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4]
qf: [0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6]
"max\rsegments": 20
