#include "integrators/serial_kernels.hpp"

#include <cmath>

namespace rnsim::detail {

namespace {

// raw access; the vectors are serial (checked when installing)
inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
inline sunrealtype* dat(N_Vector v) { return NV_DATA_S(v); }

// z = a x + b y. The stock kernel has special cases; for a, b = +-1 they coincide exactly with
// a x + b y (multiplying by +-1 is exact), but a == b and a == -b are computed as a (x +- y),
// which rounds differently, so those two are kept.
void linearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  const sunrealtype* yd = dat(y);
  sunrealtype* zd = dat(z);
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b * yd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

void constant(sunrealtype c, N_Vector z) {
  const sunindextype n = len(z);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  const sunrealtype* yd = dat(y);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  const sunrealtype* yd = dat(y);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

// c x; the stock special cases (copy for 1, negation for -1) are exact, so they coincide
void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void addConst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

// reductions in index order, as the stock kernels sum
sunrealtype dotProd(N_Vector x, N_Vector y) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  const sunrealtype* yd = dat(y);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) s += xd[i] * yd[i];
  return s;
}

sunrealtype maxNorm(N_Vector x) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype m = 0.0;
  for (sunindextype i = 0; i < n; ++i)
    if (std::fabs(xd[i]) > m) m = std::fabs(xd[i]);
  return m;
}

sunrealtype wSqrSum(N_Vector x, N_Vector w) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  const sunrealtype* wd = dat(w);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const sunrealtype p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

sunrealtype wrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(wSqrSum(x, w) / static_cast<sunrealtype>(len(x)));
}

sunrealtype minimum(N_Vector x) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype m = xd[0];
  for (sunindextype i = 1; i < n; ++i)
    if (xd[i] < m) m = xd[i];
  return m;
}

void compare(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}

// z = sum_k c_k X_k, accumulated in k order per element (as the stock kernel and CVODE's
// fallback through scale + linear sums do)
int linearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    linearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = len(z);
  sunrealtype* zd = dat(z);
  if (X[0] == z && c[0] == 1.0) {
    for (int k = 1; k < nvec; ++k) {
      const sunrealtype* xd = dat(X[k]);
      const sunrealtype ck = c[k];
      for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xd[i];
    }
    return 0;
  }
  if (X[0] == z) {
    const sunrealtype c0 = c[0];
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c0;
  } else {
    const sunrealtype* x0 = dat(X[0]);
    const sunrealtype c0 = c[0];
    for (sunindextype i = 0; i < n; ++i) zd[i] = c0 * x0[i];
  }
  for (int k = 1; k < nvec; ++k) {
    const sunrealtype* xd = dat(X[k]);
    const sunrealtype ck = c[k];
    for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xd[i];
  }
  return 0;
}

// Z_k = a_k x + Y_k
int scaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    linearSum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* yd = dat(Y[k]);
    sunrealtype* zd = dat(Z[k]);
    const sunrealtype ak = a[k];
    for (sunindextype i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
  }
  return 0;
}

}  // namespace

bool installSerialKernels(N_Vector v) {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return false;
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linearSum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = absolute;
  o->nvinv = inv;
  o->nvaddconst = addConst;
  o->nvdotprod = dotProd;
  o->nvmaxnorm = maxNorm;
  o->nvwrmsnorm = wrmsNorm;
  o->nvmin = minimum;
  o->nvcompare = compare;
  o->nvdotprodlocal = dotProd;
  o->nvmaxnormlocal = maxNorm;
  o->nvminlocal = minimum;
  o->nvwsqrsumlocal = wSqrSum;
  // fused operations (off in a new serial vector: CVODE then loops over the single kernels,
  // which gives the same numbers in more calls)
  o->nvlinearcombination = linearCombination;
  o->nvscaleaddmulti = scaleAddMulti;
  return true;
}

}  // namespace rnsim::detail
