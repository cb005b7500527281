#pragma once
/// The quaternion inputs' check (base_quaternion, an ee_goal orientation): one tolerance, then
/// normalised. Internal to planning/ and experiments/.

#include <cmath>
#include <limits>
#include <string>

#include "engine/error.hpp"
#include "engine/spatial.hpp"

namespace rnsim {

/// |norm - 1| a quaternion input may have, as `simulate` allows for a plan file's base
/// orientation: within it the value is normalised before use (PlanConfig::resolvedFor), and files
/// record the normalised value, what the plan used; beyond it, refused.
constexpr double kUnitQuaternionTol = 1e-6;

/// q / |q|; q itself when |q| is 1 to a few roundings (a unit quaternion given in full digits
/// plans bit for bit as before) or q is zero or not finite.
inline Vec4 normalisedQuaternion(const Vec4& q) {
  const double n = q.norm();
  return std::isfinite(n) && n > 0.0 && std::abs(n - 1.0) > 4.0 * std::numeric_limits<double>::epsilon() ? Vec4(q / n)
                                                                                                         : q;
}

/// normalisedQuaternion(q) for a finite q within kUnitQuaternionTol of unit norm; else throws
/// InputError "WHAT has norm N (|norm - 1| = E > 1e-06): not a unit quaternion", N in the digits
/// that tell it from 1.
inline Vec4 unitQuaternion(const Vec4& q, const std::string& what) {
  if (!q.allFinite()) throw InputError(what + ": must be finite");
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= kUnitQuaternionTol))
    throw InputError(what + " has norm " + exactNumberText(n) + " (|norm - 1| = " + numberText(std::abs(n - 1.0)) +
                     " > " + numberText(kUnitQuaternionTol) + "): not a unit quaternion");
  return normalisedQuaternion(q);
}

}  // namespace rnsim
