// Optimised serial N_Vector kernels: see fast_nvector.h. Each function mirrors the
// arithmetic of SUNDIALS 6.4.1's src/nvector/serial/nvector_serial.c.
#include "fast_nvector.h"

#include <nvector/nvector_serial.h>

#include <cmath>

namespace aar::tanker {

namespace {

using R = sunrealtype;
using I = sunindextype;

inline R* data(N_Vector v) { return NV_DATA_S(v); }
inline I len(N_Vector v) { return NV_LENGTH_S(v); }

void linear_sum(R a, N_Vector x, R b, N_Vector y, N_Vector z) {
  const I n = len(x);
  R* zd = data(z);
  // axpy forms (z aliases y or x): y += a x
  auto axpy = [n](R c, const R* xd, R* yd) {
    if (c == 1.0) {
      for (I i = 0; i < n; ++i) yd[i] += xd[i];
    } else if (c == -1.0) {
      for (I i = 0; i < n; ++i) yd[i] -= xd[i];
    } else {
      for (I i = 0; i < n; ++i) yd[i] += c * xd[i];
    }
  };
  if (b == 1.0 && z == y) return axpy(a, data(x), data(y));
  if (a == 1.0 && z == x) return axpy(b, data(y), data(x));
  const R* xd = data(x);
  const R* yd = data(y);
  if (a == 1.0 && b == 1.0) {
    for (I i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  bool test;
  if ((test = (a == 1.0 && b == -1.0)) || (a == -1.0 && b == 1.0)) {
    const R* v1 = test ? yd : xd;
    const R* v2 = test ? xd : yd;
    for (I i = 0; i < n; ++i) zd[i] = v2[i] - v1[i];
    return;
  }
  if ((test = (a == 1.0)) || b == 1.0) {
    const R c = test ? b : a;
    const R* v1 = test ? yd : xd;
    const R* v2 = test ? xd : yd;
    for (I i = 0; i < n; ++i) zd[i] = (c * v1[i]) + v2[i];
    return;
  }
  if ((test = (a == -1.0)) || b == -1.0) {
    const R c = test ? b : a;
    const R* v1 = test ? yd : xd;
    const R* v2 = test ? xd : yd;
    for (I i = 0; i < n; ++i) zd[i] = (c * v1[i]) - v2[i];
    return;
  }
  if (a == b) {
    for (I i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (I i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (I i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

void constant(R c, N_Vector z) {
  R* zd = data(z);
  for (I i = 0, n = len(z); i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const R *xd = data(x), *yd = data(y);
  R* zd = data(z);
  for (I i = 0, n = len(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const R *xd = data(x), *yd = data(y);
  R* zd = data(z);
  for (I i = 0, n = len(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(R c, N_Vector x, N_Vector z) {
  const I n = len(x);
  R* xd = data(x);
  R* zd = data(z);
  if (z == x) {
    for (I i = 0; i < n; ++i) xd[i] *= c;
  } else if (c == 1.0) {
    for (I i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (I i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (I i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void abs_(N_Vector x, N_Vector z) {
  const R* xd = data(x);
  R* zd = data(z);
  for (I i = 0, n = len(x); i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const R* xd = data(x);
  R* zd = data(z);
  for (I i = 0, n = len(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, R b, N_Vector z) {
  const R* xd = data(x);
  R* zd = data(z);
  for (I i = 0, n = len(x); i < n; ++i) zd[i] = xd[i] + b;
}

R dot_prod(N_Vector x, N_Vector y) {
  const R *xd = data(x), *yd = data(y);
  R sum = 0.0;
  for (I i = 0, n = len(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

R max_norm(N_Vector x) {
  const R* xd = data(x);
  R max = 0.0;
  for (I i = 0, n = len(x); i < n; ++i) {
    if (std::fabs(xd[i]) > max) max = std::fabs(xd[i]);
  }
  return max;
}

R wsqr_sum(N_Vector x, N_Vector w) {
  const R *xd = data(x), *wd = data(w);
  R sum = 0.0;
  for (I i = 0, n = len(x); i < n; ++i) {
    const R p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

R wsqr_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const R *xd = data(x), *wd = data(w), *idd = data(id);
  R sum = 0.0;
  for (I i = 0, n = len(x); i < n; ++i) {
    if (idd[i] > 0.0) {
      const R p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

inline R rsqrt(R x) { return x <= 0.0 ? 0.0 : std::sqrt(x); }  // SUNRsqrt

R wrms_norm(N_Vector x, N_Vector w) { return rsqrt(wsqr_sum(x, w) / len(x)); }

R wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return rsqrt(wsqr_sum_mask(x, w, id) / len(x));
}

R min_(N_Vector x) {
  const R* xd = data(x);
  R min = xd[0];
  for (I i = 1, n = len(x); i < n; ++i) {
    if (xd[i] < min) min = xd[i];
  }
  return min;
}

R wl2_norm(N_Vector x, N_Vector w) { return rsqrt(wsqr_sum(x, w)); }

R l1_norm(N_Vector x) {
  const R* xd = data(x);
  R sum = 0.0;
  for (I i = 0, n = len(x); i < n; ++i) sum += std::fabs(xd[i]);
  return sum;
}

void compare(R c, N_Vector x, N_Vector z) {
  const R* xd = data(x);
  R* zd = data(z);
  for (I i = 0, n = len(x); i < n; ++i) zd[i] = (std::fabs(xd[i]) >= c) ? 1.0 : 0.0;
}

sunbooleantype inv_test(N_Vector x, N_Vector z) {
  const R* xd = data(x);
  R* zd = data(z);
  sunbooleantype no_zero_found = SUNTRUE;
  for (I i = 0, n = len(x); i < n; ++i) {
    if (xd[i] == 0.0) {
      no_zero_found = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return no_zero_found;
}

sunbooleantype constr_mask(N_Vector c, N_Vector x, N_Vector m) {
  const R *cd = data(c), *xd = data(x);
  R* md = data(m);
  R temp = 0.0;
  for (I i = 0, n = len(x); i < n; ++i) {
    md[i] = 0.0;
    if (cd[i] == 0.0) continue;
    const bool test = (std::fabs(cd[i]) > 1.5 && xd[i] * cd[i] <= 0.0) ||
                      (std::fabs(cd[i]) > 0.5 && xd[i] * cd[i] < 0.0);
    if (test) temp = md[i] = 1.0;
  }
  return (temp == 1.0) ? SUNFALSE : SUNTRUE;
}

R min_quotient(N_Vector num, N_Vector denom) {
  const R *nd = data(num), *dd = data(denom);
  bool not_even_once = true;
  R min = SUN_BIG_REAL;
  for (I i = 0, n = len(num); i < n; ++i) {
    if (dd[i] == 0.0) continue;
    if (!not_even_once) {
      const R q = nd[i] / dd[i];
      min = (min < q) ? min : q;  // SUNMIN(min, q)
    } else {
      min = nd[i] / dd[i];
      not_even_once = false;
    }
  }
  return min;
}

}  // namespace

bool use_fast_serial_ops(N_Vector v) {
  if (!v || !v->ops || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return false;
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs_;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot_prod;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms_norm;
  o->nvwrmsnormmask = wrms_norm_mask;
  o->nvmin = min_;
  o->nvwl2norm = wl2_norm;
  o->nvl1norm = l1_norm;
  o->nvcompare = compare;
  o->nvinvtest = inv_test;
  o->nvconstrmask = constr_mask;
  o->nvminquotient = min_quotient;
  o->nvdotprodlocal = dot_prod;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = min_;
  o->nvl1normlocal = l1_norm;
  o->nvinvtestlocal = inv_test;
  o->nvconstrmasklocal = constr_mask;
  o->nvminquotientlocal = min_quotient;
  o->nvwsqrsumlocal = wsqr_sum;
  o->nvwsqrsummasklocal = wsqr_sum_mask;
  return true;
}

}  // namespace aar::tanker
