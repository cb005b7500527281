# a key of an arm that is a mapping; yaml-cpp threw TypedBadConversion
base:
  mass: 200
  box: [1.0, 1.0, 1.0]
arms:
  - urdf: ../../models/examples/ur5_like.urdf
    {prefix: 1}: left_
