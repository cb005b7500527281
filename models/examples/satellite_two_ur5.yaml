# Example model composition: two UR5-like arms (ur5_like.urdf, beside this file) mounted on
# opposite faces of a 200 kg satellite, a solid 1 m cube. `rnsim inspect --model`, `rnsim plan
# --model` and `rnsim compose` take this file wherever they take a URDF. The schema: docs/models.md.
#
# Joint order (12): left_shoulder_pan_joint .. left_wrist_3_joint, then right_ (arm order, then
# each arm's URDF order). Total mass 200 + 2 x 20.9939 = 241.9878 kg.

name: satellite_two_ur5

base:
  name: satellite
  mass: 200             # kg
  box: [1.0, 1.0, 1.0]  # m: inertia of a solid box, 33.3 kg m^2 about each axis; CoM at the centre

arms:
  # on the +y face, the arm's base z axis along +y (roll -pi/2)
  - urdf: ur5_like.urdf
    prefix: left_
    mount: {xyz: [0, 0.5, 0], rpy: [-1.5707963267948966, 0, 0]}
  # on the -y face, the arm's base z axis along -y (roll +pi/2)
  - urdf: ur5_like.urdf
    prefix: right_
    mount: {xyz: [0, -0.5, 0], rpy: [1.5707963267948966, 0, 0]}
