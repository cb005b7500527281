# found by tests/fuzz (seed 1, mutant 53): a key that is a list; yaml-cpp threw TypedBadConversion
name: satellite_two_ur5
base:
  name: satellite
  mass: 200
  box: [1.0, 1.0, 1.0]

[urdf]: [nan, 1.8e308]
arms:
  - urdf: ../../models/examples/ur5_like.urdf
    prefix: left_
    mount: {xyz: [0, 0.5, 0], rpy: [-1.5707963267948966, 0, 0]}
