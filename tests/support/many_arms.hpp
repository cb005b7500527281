#pragma once
/// \file many_arms.hpp
/// Generated many-arm models for the dynamics tests and the scaling benchmark (no gtest).
#include <string>

namespace rnsim::test {

/// URDF text of `arms` identical 7-joint revolute arms (axes z, y, z, y, z, y, z; off-axis
/// centres of mass, full inertia tensors) around a 1 m cube base of 500 kg (full inertia tensor),
/// each arm's first joint at its own position on the cube and yaw: the many-arm models of the
/// dynamics tests and the scaling benchmark (7 x arms joints).
std::string manyArmUrdf(int arms);

}  // namespace rnsim::test
