#pragma once
/// \file integrator.hpp
/// The integrator interface of rnsim, in the SUNDIALS idiom: options with defaults, cumulative
/// statistics in CVODE's vocabulary, and an abstract Integrator implemented by CVODE (Adams, BDF)
/// and by the fixed-step explicit methods (RK4, Euler) for an OdeProblem, and by IDA for a
/// DaeProblem. Create one with makeIntegrator().
///
/// Typical use:
/// \code
///   IntegratorOptions opt;  opt.method = Method::BDF;  opt.rtol = 1e-8;
///   auto integ = makeIntegrator(problem, opt);
///   integ->reset(0.0, y0.data());
///   double t;
///   while (integ->advance(t_end, y.data(), &t) == AdvanceStatus::RootFound) { /* switch */ }
/// \endcode
#include <memory>
#include <string>
#include <vector>

#include "integrators/dae_problem.hpp"
#include "integrators/ode_problem.hpp"

namespace rnsim {

/// The integration method.
enum class Method {
  Adams,  ///< CVODE, variable-order Adams-Moulton (orders 1..12), non-stiff problems
  BDF,    ///< CVODE, variable-order backward differentiation formulas (orders 1..5), stiff problems
  RK4,    ///< classical fourth-order Runge-Kutta, fixed step options.dt
  Euler,  ///< explicit Euler, fixed step options.dt
  IDA     ///< SUNDIALS IDA, variable-order BDF (orders 1..5) on a DaeProblem F(t, y, y') = 0
};

/// The linear solver used by CVODE's Newton iteration.
enum class LinearSolverKind {
  Dense,  ///< SUNDenseMatrix + SUNLinSol_Dense; difference-quotient Jacobian unless hasJacobian()
  KLU     ///< SUNSparseMatrix (CSC) + SUNLinSol_KLU; needs OdeProblem::jacobianPattern()
};

/// The nonlinear solver of the implicit corrector (CVODE only).
enum class NonlinearSolverKind {
  Newton,     ///< SUNNonlinSol_Newton with the linear solver of options.linear_solver
  FixedPoint  ///< SUNNonlinSol_FixedPoint (functional iteration, no linear solver), non-stiff only
};

struct IntegratorOptions;
/// The nonlinear convergence coefficient CVODE (or IDA) is given: options.nonlinear_convergence_coef,
/// or for 0 the automatic choice (1 for Adams with fixed-point iteration, 0.33 (IDA's own default)
/// for IDA, else CVODE's 0.1).
double effectiveNonlinearConvergenceCoef(const IntegratorOptions& options);

/// Integrator settings with defaults, modelled on CVODE's optional inputs.
/// The fixed-step methods use dt and max_steps only.
struct IntegratorOptions {
  Method method = Method::Adams;
  /// relative tolerance (CVodeSStolerances), > 0
  double rtol = 1e-10;
  /// absolute tolerance, >= 0
  double atol = 1e-12;
  /// per-component absolute tolerance (dim n); overrides atol when non-empty
  std::vector<double> atol_vector;
  /// maximum internal steps per call of advance (CVodeSetMaxNumSteps), > 0
  long max_steps = 500000;
  /// wall-clock budget of the integrator, s, from its construction; 0 = none. Once it has run
  /// out, advance throws NumericalError "max_wall_seconds: ... ran out at t = ..." (CVODE and IDA
  /// notice it in their next callback, the fixed-step methods before their next step), so no
  /// input makes a run go on without end
  double max_wall_seconds = 3600.0;
  /// maximum |h| (CVodeSetMaxStep); 0 = unbounded
  double max_step = 0.0;
  /// first step (CVodeSetInitStep); 0 = CVODE's estimate
  double initial_step = 0.0;
  /// maximum order (CVodeSetMaxOrd), <= 12 for Adams, <= 5 for BDF; 0 = CVODE default
  int max_order = 0;
  NonlinearSolverKind nonlinear = NonlinearSolverKind::Newton;
  LinearSolverKind linear_solver = LinearSolverKind::Dense;
  /// safety factor of the nonlinear convergence test (CVodeSetNonlinConvCoef), > 0; 0 =
  /// automatic: 1 for Adams with fixed-point iteration, CVODE's 0.1 otherwise. With 1 the
  /// functional iteration mostly stops after one correction, a PECE scheme as in MATLAB's
  /// ode113; on rnsim's smooth non-stiff ODEs that reaches a given attitude accuracy with about
  /// 2/3 of the RHS evaluations of 0.1 (bench_accuracy, bench/README.md)
  double nonlinear_convergence_coef = 0.0;
  /// Project every step onto the constraint manifold via OdeProblem::project (BDF only). Only step
  /// ends are projected: an output interpolated at tout is on the manifold to interpolation
  /// accuracy; setStopTime(tout) makes the output a projected step end.
  bool projection = false;
  /// step of the fixed-step methods (RK4, Euler), > 0
  double dt = 1e-2;
  /// CVODE's vector arithmetic through rnsim's optimised kernels (serial_kernels.hpp), which
  /// give bit-identical results; false: SUNDIALS' own serial kernels (for comparison)
  bool fast_vector_kernels = true;
  /// CVODE: also evaluate the root functions at every output time (CV_NORMAL, where an output
  /// inside a step splits that step's root search). false: once per internal step (CV_ONE_STEP,
  /// outputs interpolated with CVodeGetDky), so the steps, the roots found and their times do not
  /// depend on the output times (a root located in a step moves only by rounding); a root
  /// function that changes sign twice inside one step is missed. The fixed-step methods always
  /// check once per step.
  bool roots_at_outputs = true;
};

/// "adams", "bdf", "rk4", "euler" or "ida".
std::string toString(Method method);
/// Inverse of toString(Method); throws InputError listing the valid names
/// "adams|bdf|rk4|euler|ida".
Method parseMethod(const std::string& name);
/// "dense" or "klu".
std::string toString(LinearSolverKind kind);
/// Inverse of toString(LinearSolverKind); throws InputError listing "dense|klu".
LinearSolverKind parseLinearSolver(const std::string& name);
/// "newton" or "fixedpoint".
std::string toString(NonlinearSolverKind kind);
/// Inverse of toString(NonlinearSolverKind); throws InputError listing "newton|fixedpoint".
NonlinearSolverKind parseNonlinearSolver(const std::string& name);

/// Solver counters, cumulative since the integrator was constructed (across reset()). The names
/// follow CVodeGetNum*; fixed-step methods fill steps, rhs_evals, root_evals, last_step and
/// current_time only.
struct IntegratorStats {
  long steps = 0;              ///< internal steps taken (nst)
  long rhs_evals = 0;          ///< RHS calls by the integrator proper (nfe)
  long rhs_evals_jac = 0;      ///< RHS calls for difference-quotient Jacobians (nfeLS, coloured FD)
  long jac_evals = 0;          ///< Jacobian evaluations (nje)
  long lin_setups = 0;         ///< linear solver setups (nsetups)
  long err_test_fails = 0;     ///< local error test failures (netf)
  long nonlin_iters = 0;       ///< nonlinear solver iterations (nni)
  long nonlin_conv_fails = 0;  ///< nonlinear solver convergence failures (ncfn)
  long proj_evals = 0;         ///< projection calls (nproj)
  long proj_fails = 0;         ///< projection failures (nprf)
  long root_evals = 0;         ///< root function evaluations (nge)
  double last_step = 0.0;      ///< size of the last internal step taken (hlast)
  double current_time = 0.0;   ///< time of the internal solution (tcur), may be past tout

  /// Adds the counters of other; last_step and current_time are taken from other (the later run).
  IntegratorStats& operator+=(const IntegratorStats& other);
  /// The counts accumulated since `before` (an earlier stats() of the same integrator); the last
  /// step and current time are this one's.
  IntegratorStats since(const IntegratorStats& before) const;
};

/// One counter of IntegratorStats: its key in toString(IntegratorStats), its name in output files
/// (the HDF5 datasets of per-segment statistics), the member and one line of help.
struct IntegratorStatsField {
  const char* key;                 ///< "rhs" in "steps=.. rhs=.. ..."
  const char* name;                ///< "rhs_evaluations"
  long IntegratorStats::*member;   ///< &IntegratorStats::rhs_evals
  const char* help;                ///< "RHS calls by the integrator proper (nfe)"
};

/// Every counter of IntegratorStats, in declaration order: the one list that operator+=, since(),
/// toString() and the file writers iterate, e.g.
/// \code
///   for (const IntegratorStatsField& f : kIntegratorStatsFields) out[f.name] = stats.*f.member;
/// \endcode
/// last_step and current_time are not counters (they are not summed) and are not listed.
inline constexpr IntegratorStatsField kIntegratorStatsFields[] = {
    {"steps", "steps", &IntegratorStats::steps, "internal steps taken (nst)"},
    {"rhs", "rhs_evaluations", &IntegratorStats::rhs_evals,
     "RHS (IDA: residual) calls by the integrator proper (nfe)"},
    {"rhs_jac", "rhs_evaluations_jacobian", &IntegratorStats::rhs_evals_jac,
     "RHS calls for difference-quotient Jacobians (nfeLS, coloured FD)"},
    {"jac", "jacobian_evaluations", &IntegratorStats::jac_evals, "Jacobian evaluations (nje)"},
    {"lin_setups", "linear_solver_setups", &IntegratorStats::lin_setups,
     "linear solver setups (nsetups)"},
    {"err_test_fails", "error_test_failures", &IntegratorStats::err_test_fails,
     "local error test failures (netf)"},
    {"nonlin_iters", "nonlinear_iterations", &IntegratorStats::nonlin_iters,
     "nonlinear solver iterations (nni)"},
    {"nonlin_conv_fails", "nonlinear_convergence_failures", &IntegratorStats::nonlin_conv_fails,
     "nonlinear solver convergence failures (ncfn)"},
    {"proj", "projection_evaluations", &IntegratorStats::proj_evals, "projection calls (nproj)"},
    {"proj_fails", "projection_failures", &IntegratorStats::proj_fails,
     "projection failures (nprf)"},
    {"roots", "root_evaluations", &IntegratorStats::root_evals, "root function evaluations (nge)"},
};

/// One line "steps=.. rhs=.. ..." for --verbose output: every kIntegratorStatsFields key, then
/// last_step and t.
std::string toString(const IntegratorStats& stats);

/// Why advance() returned.
enum class AdvanceStatus {
  ReachedTime,  ///< y is the state at *t_reached = tout, or at the stop time if that came first
  RootFound     ///< a root function changed sign; y is the state at the root time *t_reached
};

/// Sees the end of each internal step an Integrator accepts (Integrator::setStepObserver), e.g. to
/// take maxima at states the integration has evaluated anyway.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// (t, y) is the end of an accepted internal step (y dim n) that lies on the solution path
  /// advance() reports: no root lies between the last output and t. A step whose end lies past a
  /// returned root is reported only once advance() goes on past the root and finds no other
  /// before the step's end (never when the caller resets at the root; not when the step ends at
  /// the root itself, whose output is that state); a step that ends at the stop time is reported
  /// with the state there. Called from inside advance(), in time order;
  /// may throw (the exception leaves advance()). It runs in the integration's loop: keep it cheap
  /// and allocation-free (the planner's is).
  virtual void stepEnd(double t, const double* y) = 0;
};

/// An initial value problem solver bound to one OdeProblem (which must outlive it).
class Integrator {
 public:
  virtual ~Integrator();

  /// (Re)starts the integration at t0 with state y0 (dim n). Clears the stop time and the root
  /// state; statistics keep accumulating.
  virtual void reset(double t0, const double* y0) = 0;

  /// No internal step goes past tstop (CVodeSetStopTime); +inf removes the stop time. The stop
  /// time is one-shot: once advance() has returned at tstop it is cleared.
  virtual void setStopTime(double tstop) = 0;

  /// CVODE with options.roots_at_outputs false: the first step after reset() is estimated for an
  /// integration toward t (CVODE bounds it by a tenth of the distance), not toward the first tout,
  /// so that it does not depend on the output times either. reset() clears it (then the first
  /// tout is used). The other integrators ignore it.
  virtual void setHorizon(double /*t*/) {}

  /// Advances toward tout (CVODE's CV_NORMAL task). On return y (dim n) holds the state at
  /// *t_reached, which is tout (interpolated when the internal step went past it), the root time
  /// (RootFound) or the stop time (ReachedTime with *t_reached == tstop, when tstop lies before
  /// tout). After RootFound, calling advance() again continues past the root without reporting it
  /// a second time. Throws NumericalError when the solver fails (message: function, return flag,
  /// time and the solver's own message), InputError for inputs the solver rejects (CV_ILL_INPUT),
  /// and rethrows any exception thrown by the problem's callbacks.
  virtual AdvanceStatus advance(double tout, double* y, double* t_reached) = 0;

  /// After RootFound: flags[i] (dim numRoots()) is 0 when root function i did not fire, +1 when it
  /// fired rising and -1 when it fired falling (CVodeGetRootInfo).
  virtual void rootInfo(int* flags) const = 0;

  /// Reports the end of every accepted internal step to observer (StepObserver), from the next
  /// advance() on, across reset(); nullptr: none. The observer must outlive the integrator or be
  /// removed. CVODE with options.roots_at_outputs false (its steps are visible in CV_ONE_STEP
  /// mode), RK4 and Euler; the others throw std::logic_error for a non-null observer.
  virtual void setStepObserver(StepObserver* observer);

  /// Counters cumulative since construction.
  virtual IntegratorStats stats() const = 0;

  /// The options the integrator was built with.
  virtual const IntegratorOptions& options() const = 0;
};

/// Throws InputError (one line naming the option) when options cannot be used with problem:
/// rtol <= 0, atol < 0, atol_vector of the wrong size, dt <= 0 for fixed-step methods, max_order
/// out of range, projection without BDF or without OdeProblem::project, KLU without a pattern.
/// Method ida is refused here: it solves DaeProblems only.
void checkOptions(const OdeProblem& problem, const IntegratorOptions& options);

/// The same for a DaeProblem: method must be ida; Newton iteration with the dense linear solver
/// only (no KLU, no fixed point), no projection (constraints are equations of the DAE).
void checkOptions(const DaeProblem& problem, const IntegratorOptions& options);

/// Builds the integrator of options.method for problem (after checkOptions). The problem must
/// outlive the integrator. Call reset() before the first advance().
std::unique_ptr<Integrator> makeIntegrator(OdeProblem& problem, const IntegratorOptions& options);

/// Builds an IDA integrator (options.method == Method::IDA) for a DAE problem; reset(t0, y0) takes
/// y'(t0) from DaeProblem::consistentDerivative.
std::unique_ptr<Integrator> makeIntegrator(DaeProblem& problem, const IntegratorOptions& options);

}  // namespace rnsim
