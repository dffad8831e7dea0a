// SPDX-License-Identifier: GPL-3.0-or-later
// mapping/hull_simd.h, compiled once per target through hwy/foreach_target.h (tps/simd.cpp
// explains the scheme).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "mapping/hull_simd.cpp"
// clang-format off
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>
// clang-format on

#include <cmath>
#include <limits>

#include "mapping/hull_simd.h"

HWY_BEFORE_NAMESPACE();
namespace workspan::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

double HullSums(const double* ax, const double* ay, const double* az, std::size_t n,
                std::size_t live, const double* u, double beta, double window, bool outer,
                double* sums) {
  const hn::ScalableTag<double> d;
  using V = hn::Vec<decltype(d)>;
  const std::size_t N = hn::Lanes(d);
  const V ux = hn::Set(d, u[0]), uy = hn::Set(d, u[1]), uz = hn::Set(d, u[2]);
  const V neg_inf = hn::Set(d, -std::numeric_limits<double>::infinity());
  const V one = hn::Set(d, 1.0);
  const auto dots = [&](std::size_t k, std::size_t count, V& x, V& y, V& z, V& l) {
    l = hn::IfThenElseZero(hn::FirstN(d, live > k ? live - k : 0), one);  // 0 on the padding
    if (count >= N) {
      x = hn::LoadU(d, ax + k);
      y = hn::LoadU(d, ay + k);
      z = hn::LoadU(d, az + k);
      return hn::MulAdd(uz, z, hn::MulAdd(uy, y, hn::Mul(ux, x)));
    }
    const auto m = hn::FirstN(d, count);  // the last, partial vector: the rest reads as 0
    x = hn::MaskedLoad(m, d, ax + k);
    y = hn::MaskedLoad(m, d, ay + k);
    z = hn::MaskedLoad(m, d, az + k);
    return hn::IfThenElse(m, hn::MulAdd(uz, z, hn::MulAdd(uy, y, hn::Mul(ux, x))), neg_inf);
  };
  // One pass with a running max M: a vector whose largest d exceeds M rescales what has been
  // summed to the new M (w by e^(beta (M_old - M_new)), the outer sums of w (d - M) also
  // shifted by M_old - M_new). The lists are sorted nearest first, so that is rare. A vector
  // is skipped when all its d are below the running M by more than the window; the final M is
  // at least as large, so what is kept is a superset of the two-pass choice, never less.
  V x, y, z, l;
  double M = -std::numeric_limits<double>::infinity();
  const V vbeta = hn::Set(d, beta), floor = hn::Set(d, -700.0);
  const double cut = window / beta;  // d below M - cut: negligible
  V S = hn::Zero(d), gx = hn::Zero(d), gy = hn::Zero(d), gz = hn::Zero(d);
  V T = hn::Zero(d), tx = hn::Zero(d), ty = hn::Zero(d), tz = hn::Zero(d);
  for (std::size_t k = 0; k < n; k += N) {
    const V dk = dots(k, n - k, x, y, z, l);
    const double top = hn::GetLane(hn::MaxOfLanes(d, dk));
    if (top > M) {
      if (M > -std::numeric_limits<double>::infinity()) {
        const double shift = M - top;  // < 0
        const V f = hn::Set(d, std::exp(beta * shift)), vs = hn::Set(d, shift);
        if (outer) {  // sum w (d - M): each term's (d - M) grows by shift, w shrinks by f
          T = hn::Mul(f, hn::MulAdd(vs, S, T));
          tx = hn::Mul(f, hn::MulAdd(vs, gx, tx));
          ty = hn::Mul(f, hn::MulAdd(vs, gy, ty));
          tz = hn::Mul(f, hn::MulAdd(vs, gz, tz));
        }
        S = hn::Mul(f, S);
        gx = hn::Mul(f, gx);
        gy = hn::Mul(f, gy);
        gz = hn::Mul(f, gz);
      }
      M = top;
    } else if (top < M - cut) {
      continue;  // every lane negligible
    }
    const V e = hn::Sub(dk, hn::Set(d, M));  // d - M <= 0 (-inf past the end)
    const V w = hn::Mul(l, hn::Exp(d, hn::Max(hn::Mul(vbeta, e), floor)));
    S = hn::Add(S, w);
    gx = hn::MulAdd(w, x, gx);
    gy = hn::MulAdd(w, y, gy);
    gz = hn::MulAdd(w, z, gz);
    if (outer) {
      const V we = hn::Mul(w, hn::IfThenZeroElse(hn::IsInf(e), e));
      T = hn::Add(T, we);
      tx = hn::MulAdd(we, x, tx);
      ty = hn::MulAdd(we, y, ty);
      tz = hn::MulAdd(we, z, tz);
    }
  }
  const auto sum = [&](V v) { return hn::GetLane(hn::SumOfLanes(d, v)); };
  sums[0] = sum(S);
  sums[1] = sum(gx);
  sums[2] = sum(gy);
  sums[3] = sum(gz);
  sums[4] = sum(T);
  sums[5] = sum(tx);
  sums[6] = sum(ty);
  sums[7] = sum(tz);
  return M;
}

}  // namespace workspan::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include "tps/dispatch.h"

namespace workspan::simd {

WORKSPAN_EXPORT(HullSums);

double hull_sums(const double* ax, const double* ay, const double* az, std::size_t n,
                 std::size_t live, const double u[3], double beta, double window, bool outer,
                 double sums[8]) {
  return WORKSPAN_DISPATCH(HullSums)(ax, ay, az, n, live, u, beta, window, outer, sums);
}

}  // namespace workspan::simd
#endif  // HWY_ONCE
