#include "integrators/integrator.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/error.hpp"
#include "integrators/cvode_integrator.hpp"
#include "integrators/fixed_step_integrator.hpp"
#include "integrators/ida_integrator.hpp"

namespace rnsim {

namespace {

// one-line InputError naming the option
template <class T>
[[noreturn]] void badOption(const char* option, const char* requirement, const T& got) {
  std::ostringstream os;
  os << "integrator option " << option << ": " << requirement << ", got " << got;
  throw InputError(os.str());
}

bool isAdaptive(Method m) { return m == Method::Adams || m == Method::BDF; }

}  // namespace

Integrator::~Integrator() = default;

void Integrator::setStepObserver(StepObserver* observer) {
  if (observer != nullptr)
    throw std::logic_error("Integrator::setStepObserver: " + toString(options().method) + " reports no step ends");
}

// ---- names ----

std::string toString(Method method) {
  switch (method) {
    case Method::Adams: return "adams";
    case Method::BDF: return "bdf";
    case Method::RK4: return "rk4";
    case Method::Euler: return "euler";
    case Method::IDA: return "ida";
  }
  return "unknown";
}

Method parseMethod(const std::string& name) {
  for (Method m : {Method::Adams, Method::BDF, Method::RK4, Method::Euler, Method::IDA}) {
    if (name == toString(m)) return m;
  }
  throw InputError("integrator method: expected one of adams|bdf|rk4|euler|ida, got '" + name +
                   "'");
}

std::string toString(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::Dense: return "dense";
    case LinearSolverKind::KLU: return "klu";
  }
  return "unknown";
}

LinearSolverKind parseLinearSolver(const std::string& name) {
  for (LinearSolverKind k : {LinearSolverKind::Dense, LinearSolverKind::KLU}) {
    if (name == toString(k)) return k;
  }
  throw InputError("integrator linear solver: expected one of dense|klu, got '" + name + "'");
}

std::string toString(NonlinearSolverKind kind) {
  switch (kind) {
    case NonlinearSolverKind::Newton: return "newton";
    case NonlinearSolverKind::FixedPoint: return "fixedpoint";
  }
  return "unknown";
}

NonlinearSolverKind parseNonlinearSolver(const std::string& name) {
  for (NonlinearSolverKind k : {NonlinearSolverKind::Newton, NonlinearSolverKind::FixedPoint}) {
    if (name == toString(k)) return k;
  }
  throw InputError("integrator nonlinear solver: expected one of newton|fixedpoint, got '" + name +
                   "'");
}

// ---- statistics ----

IntegratorStats& IntegratorStats::operator+=(const IntegratorStats& o) {
  for (const IntegratorStatsField& f : kIntegratorStatsFields) this->*f.member += o.*f.member;
  last_step = o.last_step;
  current_time = o.current_time;
  return *this;
}

IntegratorStats IntegratorStats::since(const IntegratorStats& before) const {
  IntegratorStats d = *this;
  for (const IntegratorStatsField& f : kIntegratorStatsFields) d.*f.member -= before.*f.member;
  return d;
}

std::string toString(const IntegratorStats& s) {
  std::ostringstream os;
  for (const IntegratorStatsField& f : kIntegratorStatsFields) {
    os << f.key << '=' << s.*f.member << ' ';
  }
  os << "last_step=" << s.last_step << " t=" << s.current_time;
  return os.str();
}

// ---- validation ----

double effectiveNonlinearConvergenceCoef(const IntegratorOptions& o) {
  if (o.nonlinear_convergence_coef > 0.0) return o.nonlinear_convergence_coef;
  if (o.method == Method::IDA) return 0.33;
  return o.method == Method::Adams && o.nonlinear == NonlinearSolverKind::FixedPoint ? 1.0 : 0.1;
}

namespace {

// a budget the steady clock can hold (nanoseconds in 64 bits: about 292 years)
void checkWallBudget(const IntegratorOptions& o) {
  if (!(o.max_wall_seconds >= 0.0 && o.max_wall_seconds <= 1e9))
    badOption("max_wall_seconds", "must be in [0, 1e9] s", o.max_wall_seconds);
}

// the options CVODE and IDA share: tolerances, step and order bounds
void checkAdaptiveOptions(int n, const IntegratorOptions& o) {
  if (!(o.max_steps > 0)) badOption("max_steps", "must be > 0", o.max_steps);
  // tolerances
  if (!(o.rtol > 0.0) || !std::isfinite(o.rtol))
    badOption("rtol", "must be finite and > 0", o.rtol);
  if (!(o.atol >= 0.0) || !std::isfinite(o.atol))
    badOption("atol", "must be finite and >= 0", o.atol);
  if (!o.atol_vector.empty()) {
    RNSIM_CHECK_SIZE(o.atol_vector.size(), n, "integrator option atol_vector");
    for (double a : o.atol_vector) {
      if (!(a >= 0.0) || !std::isfinite(a)) {
        badOption("atol_vector", "entries must be finite and >= 0", a);
      }
    }
  }

  // step and order bounds
  if (!(o.max_step >= 0.0) || !std::isfinite(o.max_step)) {
    badOption("max_step", "must be finite and >= 0 (0 = unbounded)", o.max_step);
  }
  if (!(o.initial_step >= 0.0) || !std::isfinite(o.initial_step)) {
    badOption("initial_step", "must be finite and >= 0 (0 = estimated)", o.initial_step);
  }
  if (!(o.nonlinear_convergence_coef >= 0.0) || !std::isfinite(o.nonlinear_convergence_coef)) {
    badOption("nonlinear_convergence_coef", "must be finite and > 0 (0 = automatic)",
              o.nonlinear_convergence_coef);
  }
  const int qmax = o.method == Method::Adams ? 12 : 5;
  if (o.max_order < 0 || o.max_order > qmax) {
    badOption("max_order",
              o.method == Method::Adams ? "must be in [0, 12] for adams"
                                        : (o.method == Method::IDA ? "must be in [0, 5] for ida"
                                                                   : "must be in [0, 5] for bdf"),
              o.max_order);
  }
}

}  // namespace

void checkOptions(const OdeProblem& problem, const IntegratorOptions& o) {
  const int n = problem.size();
  if (n <= 0) badOption("problem size", "must be > 0", n);
  if (problem.numRoots() < 0) badOption("problem numRoots", "must be >= 0", problem.numRoots());
  if (o.method == Method::IDA) {
    badOption("method", "ida solves differential-algebraic problems only (rnsim simulate)", "ida");
  }
  if (!(o.max_steps > 0)) badOption("max_steps", "must be > 0", o.max_steps);
  checkWallBudget(o);

  if (!isAdaptive(o.method)) {
    // fixed-step methods: only dt matters (rtol and atol are ignored)
    if (!(o.dt > 0.0) || !std::isfinite(o.dt)) badOption("dt", "must be finite and > 0", o.dt);
    if (o.projection) {
      badOption("projection", "needs method bdf (CVODE projects BDF steps only)",
                toString(o.method));
    }
    return;
  }
  checkAdaptiveOptions(n, o);

  // projection
  if (o.projection) {
    if (o.method != Method::BDF) {
      badOption("projection", "needs method bdf (CVODE projects BDF steps only)",
                toString(o.method));
    }
    if (!problem.hasProjection()) {
      badOption("projection", "the problem implements no projection (hasProjection)", "false");
    }
  }

  // linear solver
  if (o.linear_solver == LinearSolverKind::KLU) {
    if (o.nonlinear != NonlinearSolverKind::Newton) {
      badOption("linear_solver", "klu needs nonlinear = newton", toString(o.nonlinear));
    }
    std::vector<int> colptr, rowind;
    if (!problem.jacobianPattern(colptr, rowind)) {
      badOption("linear_solver", "klu needs a Jacobian sparsity pattern (jacobianPattern)", "none");
    }
  }
}

void checkOptions(const DaeProblem& problem, const IntegratorOptions& o) {
  const int n = problem.size();
  if (n <= 0) badOption("problem size", "must be > 0", n);
  if (o.method != Method::IDA) {
    badOption("method", "a differential-algebraic problem needs ida", toString(o.method));
  }
  checkWallBudget(o);
  checkAdaptiveOptions(n, o);
  if (o.nonlinear != NonlinearSolverKind::Newton) {
    badOption("nonlinear", "ida iterates by Newton only", toString(o.nonlinear));
  }
  if (o.linear_solver != LinearSolverKind::Dense) {
    badOption("linear_solver", "ida is built with the dense linear solver only",
              toString(o.linear_solver));
  }
  if (o.projection) {
    badOption("projection", "not used with ida (constraints are equations of the DAE)", "true");
  }
}

// ---- factory ----

std::unique_ptr<Integrator> makeIntegrator(OdeProblem& problem, const IntegratorOptions& options) {
  switch (options.method) {
    case Method::Adams:
    case Method::BDF: return std::make_unique<CvodeIntegrator>(problem, options);
    case Method::RK4:
    case Method::Euler: return std::make_unique<FixedStepIntegrator>(problem, options);
    case Method::IDA: checkOptions(problem, options);  // throws: ida needs a DaeProblem
  }
  throw InputError("integrator method: unknown value " +
                   std::to_string(static_cast<int>(options.method)));
}

std::unique_ptr<Integrator> makeIntegrator(DaeProblem& problem, const IntegratorOptions& options) {
  return std::make_unique<IdaIntegrator>(problem, options);
}

}  // namespace rnsim
