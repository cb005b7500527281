# found by tests/fuzz (seed 1, mutant 3100): a carriage return in a number, quoted raw into the message
base:
  mass: 200
  box: [1.0, 1.0, 1.0]
arms:
  - urdf: ../../models/examples/ur5_like.urdf
    prefix: left_
    mount: {xyz: ["0\rx", 0.5, 0], rpy: [0, 0, 0]}
