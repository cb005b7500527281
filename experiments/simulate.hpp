#pragma once
/// \file simulate.hpp
/// `rnsim simulate`: a plan (HDF5 from `rnsim plan`) driven at torque level with the base free.
/// Reads the plan's URDF, joint path (positions, rates, accelerations) and initial base state,
/// integrates engine/free_floating_ode.hpp with feedforward torques and optional PD tracking,
/// and writes the trajectory layout version 1 plus /trajectory/joint_torque and
/// /trajectory/tracking_error (docs/hdf5-layout.md).
#include <string>
#include <vector>

#include "engine/free_floating_ode.hpp"
#include "integrators/integrator.hpp"

namespace rnsim {

struct SimulateConfig {
  std::string plan;        ///< input plan file
  std::string out;         ///< output file
  double kp = 0.0, kd = 0.0;
  bool feedforward = true;
  std::vector<double> initial_joint_offset;  ///< start this far off the plan's first angles (N or empty)
  bool momentum_projection = true;  ///< with integrator.projection: also keep [P; L] at its initial value
  /// "plan-ode": integrate the plan's own RNS law alongside (smooth, exact to the tolerance;
  /// needs the plan's /config and /segments); "samples": quintic Hermite through the written
  /// samples (C2; works for any trajectory file with joint accelerations).
  std::string reference = "plan-ode";
  IntegratorOptions integrator = defaultIntegrator();

  /// CVODE BDF with Newton, dense linear solver and quaternion projection: with tracking gains
  /// of 1e4 and up the closed loop is stiff.
  static IntegratorOptions defaultIntegrator() {
    IntegratorOptions o;
    o.method = Method::BDF;
    o.nonlinear = NonlinearSolverKind::Newton;
    o.projection = true;
    return o;
  }
  /// The integrator `rnsim simulate` picks when none is named ("auto"): CVODE Adams with
  /// fixed-point iteration for feedforward only (kp = kd = 0: the ODE is as smooth and non-stiff
  /// as the plan's, and Adams needs a third of BDF's RHS evaluations for 30x less error,
  /// bench/README.md), BDF as defaultIntegrator() as soon as a PD gain is set (high gains make
  /// the loop stiff: bench_stiff). Tolerances and limits are kept from `integrator`.
  IntegratorOptions automaticIntegrator() const;
  void validate() const;  ///< throws InputError naming the field
};

/// The plan as read back from its file.
struct PlanFile {
  std::string path, urdf;
  std::vector<double> time;
  std::vector<VecX> q, qd, qdd;
  BasePose base0;
  Vec6 twist0 = Vec6::Zero();  ///< [v0; w0] world at the first sample
  double goal_tol = 1e-6;
  // the planner's set-up, for the "plan-ode" reference
  bool has_planner = false;
  ReactionlessOptions planner;
  double tf = 0.0;
  VecX goal;
  std::vector<double> segment_start, segment_end;
};

/// Reads a plan file; throws IoError / InputError naming the file and the missing or bad part.
PlanFile readPlanFile(const std::string& path);

struct SimulateResult {
  std::vector<double> time;
  std::vector<VecX> state;  ///< [r0, q0, theta, v0, w0, theta', reference states] per sample (FreeFloatingOde)
  std::vector<VecX> accel;  ///< [v0'; w0'; theta''] per sample
  std::vector<FreeFloatingSample> sample;
  std::string stop_reason = "completed";
  bool goal_reached = false;     ///< final theta within the plan's goal_tol of its final theta
  double goal_error = 0.0;       ///< max-abs, against the plan's final joint positions
  double max_tracking_error = 0.0;
  double max_joint_torque = 0.0;
  double max_attitude_deviation = 0.0, max_base_displacement = 0.0, final_base_displacement = 0.0;
  double max_angular_momentum = 0.0, max_linear_momentum = 0.0;
  double max_quaternion_norm_error = 0.0;
  double kinetic_energy_max = 0.0;
  long rhs_evaluations = 0;
  IntegratorStats stats;
  double wall_seconds = 0.0;
};

/// Runs the simulation of plan over its time span, sampled at the plan's sample times.
SimulateResult runSimulation(const Model& model, const PlanFile& plan, const SimulateConfig& config);

/// Writes the result (temporary name, renamed when complete).
void writeSimulationFile(const std::string& path, const Model& model, const PlanFile& plan,
                         const SimulateConfig& config, const SimulateResult& result);

}  // namespace rnsim
