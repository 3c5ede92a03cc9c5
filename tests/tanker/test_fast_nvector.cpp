// The optimised serial N_Vector kernels (services/tanker/model/fast_nvector.h) give the
// same bits as SUNDIALS' own serial kernels, for every operation and special case.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <functional>
#include <random>
#include <vector>

#include "fast_nvector.h"

namespace {

struct Pair {
  SUNContext ctx = nullptr;
  N_Vector lib[4] = {}, fast[4] = {};
  explicit Pair(int n, unsigned seed) {
    SUNContext_Create(nullptr, &ctx);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 4; ++k) {
      lib[k] = N_VNew_Serial(n, ctx);
      fast[k] = N_VNew_Serial(n, ctx);
      aar::tanker::use_fast_serial_ops(fast[k]);
      for (int i = 0; i < n; ++i) {
        double v = u(rng);
        if (i % 7 == 3) v = 0.0;  // zeros for inv_test / min_quotient / constr_mask
        if (k == 3) v = std::floor(v);  // -3..2: constraint codes
        NV_Ith_S(lib[k], i) = NV_Ith_S(fast[k], i) = v;
      }
    }
  }
  ~Pair() {
    for (int k = 0; k < 4; ++k) {
      N_VDestroy(lib[k]);
      N_VDestroy(fast[k]);
    }
    SUNContext_Free(&ctx);
  }
  bool same(int k) const {
    return std::memcmp(NV_DATA_S(lib[k]), NV_DATA_S(fast[k]), sizeof(double) * NV_LENGTH_S(lib[k])) == 0;
  }
  bool all_same() const { return same(0) && same(1) && same(2) && same(3); }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(FastNVector, OperationsTableIsReplacedOnlyForSerialVectors) {
  SUNContext ctx;
  SUNContext_Create(nullptr, &ctx);
  N_Vector v = N_VNew_Serial(4, ctx);
  N_Vector w = N_VNew_Serial(4, ctx);
  EXPECT_TRUE(aar::tanker::use_fast_serial_ops(v));
  EXPECT_NE(v->ops->nvlinearsum, w->ops->nvlinearsum);
  N_Vector c = N_VClone(v);  // clones keep the kernels (CVODE's work vectors)
  EXPECT_EQ(c->ops->nvlinearsum, v->ops->nvlinearsum);
  EXPECT_FALSE(aar::tanker::use_fast_serial_ops(nullptr));
  N_VDestroy(c);
  N_VDestroy(v);
  N_VDestroy(w);
  SUNContext_Free(&ctx);
}

TEST(FastNVector, LinearSumAllSpecialCasesBitIdentical) {
  const double coef[] = {1.0, -1.0, 0.0, 0.37, -2.5, 2.5};
  for (double a : coef) {
    for (double b : coef) {
      for (int alias = 0; alias < 3; ++alias) {  // z distinct, z == x, z == y
        Pair p(80, 7);
        auto run = [&](N_Vector* v) {
          N_Vector z = alias == 0 ? v[2] : (alias == 1 ? v[0] : v[1]);
          N_VLinearSum(a, v[0], b, v[1], z);
        };
        run(p.lib);
        run(p.fast);
        EXPECT_TRUE(p.all_same()) << "a " << a << " b " << b << " alias " << alias;
      }
    }
  }
}

TEST(FastNVector, EveryOtherOperationBitIdentical) {
  using Op = std::function<double(N_Vector*)>;
  const std::vector<std::pair<const char*, Op>> ops = {
      {"const", [](N_Vector* v) { N_VConst(0.3, v[2]); return 0.0; }},
      {"prod", [](N_Vector* v) { N_VProd(v[0], v[1], v[2]); return 0.0; }},
      {"div", [](N_Vector* v) { N_VDiv(v[0], v[1], v[2]); return 0.0; }},
      {"scale", [](N_Vector* v) { N_VScale(0.7, v[0], v[2]); return 0.0; }},
      {"scale1", [](N_Vector* v) { N_VScale(1.0, v[0], v[2]); return 0.0; }},
      {"scale-1", [](N_Vector* v) { N_VScale(-1.0, v[0], v[2]); return 0.0; }},
      {"scaleby", [](N_Vector* v) { N_VScale(1.3, v[0], v[0]); return 0.0; }},
      {"abs", [](N_Vector* v) { N_VAbs(v[0], v[2]); return 0.0; }},
      {"inv", [](N_Vector* v) { N_VInv(v[0], v[2]); return 0.0; }},
      {"addconst", [](N_Vector* v) { N_VAddConst(v[0], 0.25, v[2]); return 0.0; }},
      {"dotprod", [](N_Vector* v) { return N_VDotProd(v[0], v[1]); }},
      {"maxnorm", [](N_Vector* v) { return N_VMaxNorm(v[0]); }},
      {"wrmsnorm", [](N_Vector* v) { return N_VWrmsNorm(v[0], v[1]); }},
      {"wrmsnormmask", [](N_Vector* v) { return N_VWrmsNormMask(v[0], v[1], v[2]); }},
      {"min", [](N_Vector* v) { return N_VMin(v[0]); }},
      {"wl2norm", [](N_Vector* v) { return N_VWL2Norm(v[0], v[1]); }},
      {"l1norm", [](N_Vector* v) { return N_VL1Norm(v[0]); }},
      {"compare", [](N_Vector* v) { N_VCompare(1.0, v[0], v[2]); return 0.0; }},
      {"invtest", [](N_Vector* v) { return double(N_VInvTest(v[0], v[2])); }},
      {"constrmask", [](N_Vector* v) { return double(N_VConstrMask(v[3], v[0], v[2])); }},
      {"minquotient", [](N_Vector* v) { return N_VMinQuotient(v[0], v[1]); }},
      {"wsqrsumlocal", [](N_Vector* v) { return N_VWSqrSumLocal(v[0], v[1]); }},
      {"wsqrsummasklocal", [](N_Vector* v) { return N_VWSqrSumMaskLocal(v[0], v[1], v[2]); }},
      {"dotprodlocal", [](N_Vector* v) { return N_VDotProdLocal(v[0], v[1]); }},
      {"maxnormlocal", [](N_Vector* v) { return N_VMaxNormLocal(v[0]); }},
      {"minlocal", [](N_Vector* v) { return N_VMinLocal(v[0]); }},
      {"l1normlocal", [](N_Vector* v) { return N_VL1NormLocal(v[0]); }},
      {"invtestlocal", [](N_Vector* v) { return double(N_VInvTestLocal(v[0], v[2])); }},
      {"minquotientlocal", [](N_Vector* v) { return N_VMinQuotientLocal(v[0], v[1]); }},
  };
  for (const auto& [name, op] : ops) {
    for (int n : {1, 5, 80}) {
      Pair p(n, 11 + n);
      const double a = op(p.lib), b = op(p.fast);
      EXPECT_TRUE(same_bits(a, b)) << name << " n " << n << ": " << a << " vs " << b;
      EXPECT_TRUE(p.all_same()) << name << " n " << n;
    }
  }
}
