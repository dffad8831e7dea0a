// SPDX-License-Identifier: GPL-3.0-or-later
// The spline's hot loops for every instruction set Highway targets (tps/simd.h). This file
// is compiled once per target through hwy/foreach_target.h (each pass with that target's
// instruction set enabled by attributes, the rest of the program stays on the baseline);
// WORKSPAN_DISPATCH (tps/dispatch.h) calls the best one the CPU has, or the one select_target
// chose.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "tps/simd.cpp"
// clang-format off
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>
// clang-format on

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include "tps/simd.h"

HWY_BEFORE_NAMESPACE();
namespace workspan::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

// ln x for x >= the smallest normal double (the callers clamp): Highway's Log without its
// rescaling of subnormal inputs.
HWY_INLINE V LogNormal(D d, V x) {
  return hn::impl::Log<D, V, /*kAllowSubnormals=*/false>(d, x);
}

// U(r) from the squared distance r2 (tps/kernel.h, kernel_value).
template <Kernel K>
HWY_INLINE V KernelOfR2(D d, V r2, V support) {
  if constexpr (K == Kernel::Paper) {
    // r^2 ln r^2, and 0 at r = 0 (eq. 3): 0 times the finite log of the smallest normal.
    const V tiny = hn::Set(d, std::numeric_limits<double>::min());
    return hn::Mul(r2, LogNormal(d, hn::Max(r2, tiny)));
  } else if constexpr (K == Kernel::Biharmonic) {
    return hn::Sqrt(r2);
  } else {
    const V q = hn::Div(hn::Sqrt(r2), support);
    const V a = hn::Max(hn::Sub(hn::Set(d, 1.0), q), hn::Zero(d));
    const V a2 = hn::Mul(a, a);
    return hn::Mul(hn::Mul(a2, a2), hn::MulAdd(hn::Set(d, 4.0), q, hn::Set(d, 1.0)));
  }
}

// (dU/dr) / r from the squared distance (tps/kernel.h, kernel_derivative_over_r).
template <Kernel K>
HWY_INLINE V DerivativeOverR(D d, V r2, V support) {
  const auto positive = hn::Lt(hn::Zero(d), r2);
  if constexpr (K == Kernel::Paper) {
    const V tiny = hn::Set(d, std::numeric_limits<double>::min());
    const V l = LogNormal(d, hn::Max(r2, tiny));
    return hn::IfThenElseZero(positive, hn::Mul(hn::Set(d, 2.0), hn::Add(l, hn::Set(d, 1.0))));
  } else if constexpr (K == Kernel::Biharmonic) {
    const V tiny = hn::Set(d, std::numeric_limits<double>::min());
    return hn::IfThenElseZero(positive, hn::Div(hn::Set(d, 1.0), hn::Sqrt(hn::Max(r2, tiny))));
  } else {
    const V q = hn::Div(hn::Sqrt(r2), support);
    const V a = hn::Max(hn::Sub(hn::Set(d, 1.0), q), hn::Zero(d));
    const double s = hn::GetLane(support);
    return hn::Mul(hn::Mul(hn::Set(d, -20.0 / (s * s)), a), hn::Mul(a, a));
  }
}

template <Kernel K>
HWY_INLINE void KernelMatrixLowerT(const double* cx, const double* cy, const double* cz,
                                   std::size_t n, double support, std::size_t begin,
                                   std::size_t end, double* out) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V sup = hn::Set(d, support);
  HWY_ALIGN double bx[HWY_MAX_BYTES / sizeof(double)], by[HWY_MAX_BYTES / sizeof(double)],
      bz[HWY_MAX_BYTES / sizeof(double)], bu[HWY_MAX_BYTES / sizeof(double)];
  for (std::size_t j = begin; j < end; ++j) {
    const V xj = hn::Set(d, cx[j]), yj = hn::Set(d, cy[j]), zj = hn::Set(d, cz[j]);
    double* col = out + j * n;
    std::size_t i = j;
    for (; i + N <= n; i += N) {
      const V dx = hn::Sub(hn::LoadU(d, cx + i), xj);
      const V dy = hn::Sub(hn::LoadU(d, cy + i), yj);
      const V dz = hn::Sub(hn::LoadU(d, cz + i), zj);
      const V r2 = hn::MulAdd(dx, dx, hn::MulAdd(dy, dy, hn::Mul(dz, dz)));
      hn::StoreU(KernelOfR2<K>(d, r2, sup), d, col + i);
    }
    if (i < n) {  // the last rows through a padded block (padding: the centre j itself)
      const std::size_t rest = n - i;
      for (std::size_t k = 0; k < N; ++k) {
        bx[k] = k < rest ? cx[i + k] : cx[j];
        by[k] = k < rest ? cy[i + k] : cy[j];
        bz[k] = k < rest ? cz[i + k] : cz[j];
      }
      const V dx = hn::Sub(hn::Load(d, bx), xj);
      const V dy = hn::Sub(hn::Load(d, by), yj);
      const V dz = hn::Sub(hn::Load(d, bz), zj);
      const V r2 = hn::MulAdd(dx, dx, hn::MulAdd(dy, dy, hn::Mul(dz, dz)));
      hn::Store(KernelOfR2<K>(d, r2, sup), d, bu);
      for (std::size_t k = 0; k < rest; ++k) col[i + k] = bu[k];
    }
  }
}

void KernelMatrixLower(Kernel kernel, const double* cx, const double* cy, const double* cz,
                       std::size_t n, double support, std::size_t begin, std::size_t end,
                       double* K) {
  switch (kernel) {
    case Kernel::Paper:
      return KernelMatrixLowerT<Kernel::Paper>(cx, cy, cz, n, support, begin, end, K);
    case Kernel::Biharmonic:
      return KernelMatrixLowerT<Kernel::Biharmonic>(cx, cy, cz, n, support, begin, end, K);
    case Kernel::Wendland:
      return KernelMatrixLowerT<Kernel::Wendland>(cx, cy, cz, n, support, begin, end, K);
  }
}

template <Kernel K>
HWY_INLINE void EvaluateT(const Centres& c, const double* const x[3], std::size_t m,
                          double* const out[3]) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V sup = hn::Set(d, c.support);
  const double* A = c.affine;
  for (std::size_t i = 0; i < m; ++i) {
    const double p[3] = {(x[0][i] - c.centre[0]) * c.inv_scale,
                         (x[1][i] - c.centre[1]) * c.inv_scale,
                         (x[2][i] - c.centre[2]) * c.inv_scale};
    const V px = hn::Set(d, p[0]), py = hn::Set(d, p[1]), pz = hn::Set(d, p[2]);
    V ax = hn::Zero(d), ay = hn::Zero(d), az = hn::Zero(d);
    for (std::size_t k = 0; k < c.count; k += N) {
      const V dx = hn::Sub(hn::LoadU(d, c.x + k), px);
      const V dy = hn::Sub(hn::LoadU(d, c.y + k), py);
      const V dz = hn::Sub(hn::LoadU(d, c.z + k), pz);
      const V u = KernelOfR2<K>(d, hn::MulAdd(dx, dx, hn::MulAdd(dy, dy, hn::Mul(dz, dz))), sup);
      ax = hn::MulAdd(hn::LoadU(d, c.wx + k), u, ax);
      ay = hn::MulAdd(hn::LoadU(d, c.wy + k), u, ay);
      az = hn::MulAdd(hn::LoadU(d, c.wz + k), u, az);
    }
    const double sums[3] = {hn::GetLane(hn::SumOfLanes(d, ax)), hn::GetLane(hn::SumOfLanes(d, ay)),
                            hn::GetLane(hn::SumOfLanes(d, az))};
    for (int k = 0; k < 3; ++k) {
      const double* a = A + 4 * k;  // output k: b0_k, b1_k, b2_k, b3_k
      out[k][i] = a[0] + (a[1] * p[0] + a[2] * p[1] + a[3] * p[2]) + sums[k];
    }
  }
}

void Evaluate(const Centres& c, const double* const x[3], std::size_t m, double* const out[3]) {
  switch (c.kernel) {
    case Kernel::Paper:
      return EvaluateT<Kernel::Paper>(c, x, m, out);
    case Kernel::Biharmonic:
      return EvaluateT<Kernel::Biharmonic>(c, x, m, out);
    case Kernel::Wendland:
      return EvaluateT<Kernel::Wendland>(c, x, m, out);
  }
}

template <Kernel K>
HWY_INLINE void JacobianT(const Centres& c, const double* const x[3], std::size_t m,
                          double* const out[9]) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V sup = hn::Set(d, c.support);
  const double* A = c.affine;
  for (std::size_t i = 0; i < m; ++i) {
    const V px = hn::Set(d, (x[0][i] - c.centre[0]) * c.inv_scale);
    const V py = hn::Set(d, (x[1][i] - c.centre[1]) * c.inv_scale);
    const V pz = hn::Set(d, (x[2][i] - c.centre[2]) * c.inv_scale);
    V j[9];
    for (V& v : j) v = hn::Zero(d);
    for (std::size_t k = 0; k < c.count; k += N) {
      // d = x^ - c^_k; grad_x^ U(||d||) = (U'/r) d.
      const V dx = hn::Sub(px, hn::LoadU(d, c.x + k));
      const V dy = hn::Sub(py, hn::LoadU(d, c.y + k));
      const V dz = hn::Sub(pz, hn::LoadU(d, c.z + k));
      const V f =
          DerivativeOverR<K>(d, hn::MulAdd(dx, dx, hn::MulAdd(dy, dy, hn::Mul(dz, dz))), sup);
      const V fw[3] = {hn::Mul(f, hn::LoadU(d, c.wx + k)), hn::Mul(f, hn::LoadU(d, c.wy + k)),
                       hn::Mul(f, hn::LoadU(d, c.wz + k))};
      for (int r = 0; r < 3; ++r) {
        j[3 * r + 0] = hn::MulAdd(fw[r], dx, j[3 * r + 0]);
        j[3 * r + 1] = hn::MulAdd(fw[r], dy, j[3 * r + 1]);
        j[3 * r + 2] = hn::MulAdd(fw[r], dz, j[3 * r + 2]);
      }
    }
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col)  // J(r, col) = b_{col+1, r} + sum, then the chain rule
        out[3 * r + col][i] =
            (A[4 * r + 1 + col] + hn::GetLane(hn::SumOfLanes(d, j[3 * r + col]))) * c.inv_scale;
  }
}

void Jacobian(const Centres& c, const double* const x[3], std::size_t m, double* const out[9]) {
  switch (c.kernel) {
    case Kernel::Paper:
      return JacobianT<Kernel::Paper>(c, x, m, out);
    case Kernel::Biharmonic:
      return JacobianT<Kernel::Biharmonic>(c, x, m, out);
    case Kernel::Wendland:
      return JacobianT<Kernel::Wendland>(c, x, m, out);
  }
}

// Y += A X over the columns [begin, end) of A's lower triangle (tps/simd.h,
// symmetric_lower_product), for Kc columns of X.
template <int Kc>
HWY_INLINE void SymmetricLowerProductT(const double* A, std::size_t lda, std::size_t m,
                                       const double* X, std::size_t begin, std::size_t end,
                                       double* Y) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  for (std::size_t j = begin; j < end; ++j) {
    const double* a = A + j * lda;
    V xj[Kc], dot[Kc];
    for (int c = 0; c < Kc; ++c) {
      xj[c] = hn::Set(d, X[j + c * m]);
      dot[c] = hn::Zero(d);
    }
    std::size_t i = j + 1;
    for (; i + N <= m; i += N) {
      const V av = hn::LoadU(d, a + i);
      for (int c = 0; c < Kc; ++c) {
        double* y = Y + c * m + i;
        hn::StoreU(hn::MulAdd(av, xj[c], hn::LoadU(d, y)), d, y);
        dot[c] = hn::MulAdd(av, hn::LoadU(d, X + c * m + i), dot[c]);
      }
    }
    double tail[Kc] = {};
    for (; i < m; ++i) {
      for (int c = 0; c < Kc; ++c) {
        Y[c * m + i] += a[i] * X[j + c * m];
        tail[c] += a[i] * X[c * m + i];
      }
    }
    for (int c = 0; c < Kc; ++c)
      Y[c * m + j] += a[j] * X[j + c * m] + (hn::GetLane(hn::SumOfLanes(d, dot[c])) + tail[c]);
  }
}

void SymmetricLowerProduct(const double* A, std::size_t lda, std::size_t m, const double* X,
                           std::size_t k, std::size_t begin, std::size_t end, double* Y) {
  switch (k) {
    case 1:
      return SymmetricLowerProductT<1>(A, lda, m, X, begin, end, Y);
    case 2:
      return SymmetricLowerProductT<2>(A, lda, m, X, begin, end, Y);
    case 3:
      return SymmetricLowerProductT<3>(A, lda, m, X, begin, end, Y);
    default:
      return SymmetricLowerProductT<4>(A, lda, m, X, begin, end, Y);
  }
}

// The columns [begin, end) of the null-space projection (tps/simd.h, project_lower).
void ProjectLower(double* K, std::size_t n, const double* Vh, const double* X, double sign,
                  double lambda, std::size_t begin, std::size_t end, double* colsum) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V s = hn::Set(d, sign);
  for (std::size_t j = begin; j < end; ++j) {
    double* col = K + j * n;
    V vj[4], xj[4];
    for (int k = 0; k < 4; ++k) {
      vj[k] = hn::Set(d, Vh[j + k * n]);
      xj[k] = hn::Set(d, X[j + k * n]);
    }
    const bool in_a = j >= 4;
    double diagonal = col[j];
    for (int k = 0; k < 4; ++k)
      diagonal -= Vh[j + k * n] * X[j + k * n] + X[j + k * n] * Vh[j + k * n];
    if (in_a) diagonal = sign * diagonal + lambda;
    col[j] = diagonal;
    V sum = hn::Zero(d);
    double tail = 0.0;
    std::size_t i = j + 1;
    for (; i + N <= n; i += N) {
      V v = hn::LoadU(d, col + i);
      for (int k = 0; k < 4; ++k) {
        v = hn::NegMulAdd(hn::LoadU(d, Vh + k * n + i), xj[k], v);
        v = hn::NegMulAdd(hn::LoadU(d, X + k * n + i), vj[k], v);
      }
      if (in_a) {
        v = hn::Mul(v, s);
        const V a = hn::Abs(v);
        sum = hn::Add(sum, a);
        double* c = colsum + (i - 4);
        hn::StoreU(hn::Add(hn::LoadU(d, c), a), d, c);
      }
      hn::StoreU(v, d, col + i);
    }
    for (; i < n; ++i) {
      double v = col[i];
      for (int k = 0; k < 4; ++k) {
        v -= Vh[i + k * n] * X[j + k * n];
        v -= X[i + k * n] * Vh[j + k * n];
      }
      if (in_a) {
        v *= sign;
        tail += std::abs(v);
        colsum[i - 4] += std::abs(v);
      }
      col[i] = v;
    }
    if (in_a) colsum[j - 4] += std::abs(diagonal) + (hn::GetLane(hn::SumOfLanes(d, sum)) + tail);
  }
}

std::int64_t ThisTarget() {
  return HWY_TARGET;
}

}  // namespace workspan::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <atomic>
#include <mutex>

#include "common/error.h"
#include "tps/dispatch.h"

#if HWY_ARCH_X86
#include <cpuid.h>
#endif

namespace workspan::simd {

WORKSPAN_EXPORT(KernelMatrixLower);
WORKSPAN_EXPORT(Evaluate);
WORKSPAN_EXPORT(Jacobian);
WORKSPAN_EXPORT(SymmetricLowerProduct);
WORKSPAN_EXPORT(ProjectLower);
WORKSPAN_EXPORT(ThisTarget);

namespace {

struct TargetName {
  std::int64_t bit;
  const char* name;
  const char* what;
};
// Best first, in the order of the dispatch tables (tps/dispatch.h). The last is Highway's
// portable baseline (one lane; HWY_SCALAR in Highway 1.0.3 with GCC 12, HWY_EMU128
// elsewhere), compiled for the x86-64 baseline.
constexpr std::int64_t kBaseline = HWY_EMU128 | HWY_SCALAR;
constexpr TargetName kTargets[kDispatchTargets] = {
    {HWY_AVX3, "avx3", "AVX-512"},
    {HWY_AVX2, "avx2", "AVX2 and FMA"},
    {HWY_SSE4, "sse4", "SSE4.2"},
    {HWY_SSSE3, "ssse3", "SSSE3"},
    {kBaseline, "scalar", "the x86-64 baseline"},
};

// The targets this CPU runs (Highway's bits), from CPUID and the state the OS saves (XCR0):
// each needs every feature Highway compiles it with (hwy/ops/set_macros-inl.h, 1.0.3:
// ssse3; sse4 adds sse4.1, sse4.2, pclmul, aes; avx2 adds avx, avx2, bmi, bmi2, fma, f16c; avx3
// adds avx512f, avx512vl, avx512dq, avx512bw).
std::int64_t detect_cpu_targets() {
  std::int64_t mask = kBaseline;
#if HWY_ARCH_X86
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return mask;
  const auto has = [](unsigned reg, int bit) { return (reg >> bit) & 1u; };
  const bool sse2 = has(d, 26), ssse3 = has(c, 9), sse41 = has(c, 19), sse42 = has(c, 20);
  const bool pclmul = has(c, 1), aes = has(c, 25), fma = has(c, 12), f16c = has(c, 29);
  const bool osxsave = has(c, 27), avx = has(c, 28);
  unsigned b7 = 0;
  if (__get_cpuid_max(0, nullptr) >= 7) {
    unsigned a7 = 0, c7 = 0, d7 = 0;
    __cpuid_count(7, 0, a7, b7, c7, d7);
  }
  const bool bmi = has(b7, 3), avx2 = has(b7, 5), bmi2 = has(b7, 8);
  const bool avx512f = has(b7, 16), avx512dq = has(b7, 17), avx512bw = has(b7, 30),
             avx512vl = has(b7, 31);
  unsigned xcr0 = 0;
  if (osxsave) {
    unsigned hi = 0;
    __asm__ volatile("xgetbv" : "=a"(xcr0), "=d"(hi) : "c"(0));
  }
  const bool os_ymm = (xcr0 & 0x6u) == 0x6u, os_zmm = (xcr0 & 0xe6u) == 0xe6u;
  const bool t_ssse3 = sse2 && ssse3;
  const bool t_sse4 = t_ssse3 && sse41 && sse42 && pclmul && aes;
  const bool t_avx2 = t_sse4 && avx && avx2 && bmi && bmi2 && fma && f16c && os_ymm;
  const bool t_avx3 = t_avx2 && avx512f && avx512vl && avx512dq && avx512bw && os_zmm;
  if (t_ssse3) mask |= HWY_SSSE3;
  if (t_sse4) mask |= HWY_SSE4;
  if (t_avx2) mask |= HWY_AVX2;
  if (t_avx3) mask |= HWY_AVX3;
#endif
  return mask;
}

std::atomic<std::int64_t> g_mocked_cpu{0};  // set_cpu_targets_for_test's mask, 0: the CPU's
std::atomic<int> g_index{-1};               // the dispatch tables' entry in use, -1: not chosen

// What the CPU supports (or the mock says) and this build compiled.
std::int64_t full_mask() {
  static const std::int64_t cpu = detect_cpu_targets();
  const std::int64_t mocked = g_mocked_cpu.load(std::memory_order_relaxed);
  return ((mocked ? mocked : cpu) | kBaseline) & (HWY_TARGETS | kBaseline);
}

int best_index(std::int64_t full) {
  for (int i = 0; i < kDispatchTargets; ++i)
    if (full & kTargets[i].bit) return i;
  return kDispatchTargets - 1;
}

std::string names_of(std::int64_t mask) {
  std::string s;
  for (const TargetName& t : kTargets) {
    if (mask & t.bit) s += std::string(s.empty() ? "" : " ") + t.name;
  }
  return s;
}

void select(const std::string& name, const std::string& source) {
  const std::int64_t full = full_mask();
  if (name.empty() || name == "auto") {
    g_index.store(best_index(full), std::memory_order_relaxed);
    return;
  }
  int found = -1;
  for (int i = 0; i < kDispatchTargets; ++i)
    if (found < 0 && name == kTargets[i].name && (kTargets[i].bit & (HWY_TARGETS | kBaseline)))
      found = i;
  if (found < 0) {
    throw InputError(source + "=" + name +
                     " is not an instruction set of this build; use auto or one of: " +
                     names_of(HWY_TARGETS | kBaseline));
  }
  if (!(full & kTargets[found].bit)) {
    throw InputError(source + "=" + name + ": this CPU lacks " + kTargets[found].what +
                     "; it runs " + names_of(full) + ", so use one of those (or auto)");
  }
  g_index.store(found, std::memory_order_relaxed);
}

}  // namespace

int dispatch_index() {
  int i = g_index.load(std::memory_order_relaxed);
  if (i < 0) {
    i = best_index(full_mask());
    g_index.store(i, std::memory_order_relaxed);
  }
  return i;
}

void set_cpu_targets_for_test(std::int64_t mask) {
  g_mocked_cpu.store(mask, std::memory_order_relaxed);
  g_index.store(best_index(full_mask()), std::memory_order_relaxed);
}

std::vector<std::string> available_targets() {
  std::vector<std::string> out;
  for (const TargetName& t : kTargets)
    if (full_mask() & t.bit) out.emplace_back(t.name);
  return out;
}

std::string current_target() {
  const std::int64_t bit = WORKSPAN_DISPATCH(ThisTarget)();
  for (const TargetName& t : kTargets)
    if (t.bit & bit) return t.name;
  return "unknown";
}

void select_target(const std::string& name) {
  select(name, "the instruction set");
}

void select_target_from_environment() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* env = std::getenv("WORKSPAN_SIMD");
    select(env ? env : "", "WORKSPAN_SIMD");
  });
}

std::string describe() {
  const std::string current = current_target();
  std::string what;
  for (const TargetName& t : kTargets)
    if (current == t.name) what = t.what;
  return current + " (" + what + "; this CPU: " + names_of(full_mask()) + ")";
}

void kernel_matrix_lower(Kernel kernel, const double* cx, const double* cy, const double* cz,
                         std::size_t n, double support, std::size_t begin, std::size_t end,
                         double* K) {
  WORKSPAN_DISPATCH(KernelMatrixLower)(kernel, cx, cy, cz, n, support, begin, end, K);
}

void symmetric_lower_product(const double* A, std::size_t lda, std::size_t m, const double* X,
                             std::size_t k, std::size_t begin, std::size_t end, double* Y) {
  WORKSPAN_DISPATCH(SymmetricLowerProduct)(A, lda, m, X, k, begin, end, Y);
}

void project_lower(double* K, std::size_t n, const double* V, const double* X, double sign,
                   double lambda, std::size_t begin, std::size_t end, double* colsum) {
  WORKSPAN_DISPATCH(ProjectLower)(K, n, V, X, sign, lambda, begin, end, colsum);
}

void evaluate(const Centres& c, const double* const x[3], std::size_t m, double* const out[3]) {
  WORKSPAN_DISPATCH(Evaluate)(c, x, m, out);
}

void jacobian(const Centres& c, const double* const x[3], std::size_t m, double* const out[9]) {
  WORKSPAN_DISPATCH(Jacobian)(c, x, m, out);
}

}  // namespace workspan::simd
#endif  // HWY_ONCE
