#pragma once
/// \file fixture.hpp
/// Shared test helpers: model loading with the parser's message in the failure,
/// closeness assertions with a tolerance scale, random states.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "engine/workspace.hpp"
#include "tests/support/many_arms.hpp"

namespace rnsim::test {

/// Path of a file under the source tree, e.g. sourcePath("models/paper_dual6dof.urdf").
std::string sourcePath(const std::string& relative);

/// Loads models/<name> (or a path containing '/'); a parser error fails the test with its text.
Model loadModel(const std::string& name);

/// The paper model with an antenna on the base: one revolute joint (the last, index 12), its
/// child's CoM off the axis, an RNS block of its own whose 3 x 1 angular coupling has full column
/// rank, so it is frozen (stays still under the projection).
Model paperModelWithAntenna();

/// Every model shipped in models/.
std::vector<std::string> shippedModels();

/// gtest parameter name of a shipped model file: "paper_dual6dof.urdf" -> "paper_dual6dof".
std::string modelParamName(const ::testing::TestParamInfo<std::string>& info);

/// Multiplier for tolerances, from the environment variable RNSIM_TOL_SCALE (default 1).
double tolScale();

/// |a - b| <= atol + rtol |b| elementwise (scaled by tolScale()), reporting the worst entry.
testing::AssertionResult isClose(const Eigen::Ref<const MatX>& a, const Eigen::Ref<const MatX>& b,
                                 double atol, double rtol);

/// A random state: base pose (any orientation), joint positions within +-pi/2 (or the limits),
/// base twist and joint rates of order 1.
struct RandomState {
  BasePose base;
  VecX q, qd;
  Vec6 twist;
};
RandomState randomState(const Model& model, std::mt19937& rng);

/// Random joint positions within the model's limits clipped to +-0.8 rad, drawn uniformly from
/// the middle `fraction` of that range (start and goal angles of test plans).
std::vector<double> randomJoints(const Model& model, std::mt19937& rng, double fraction = 0.6);

/// A random unit quaternion (w, x, y, z).
Vec4 randomQuaternion(std::mt19937& rng);

}  // namespace rnsim::test
