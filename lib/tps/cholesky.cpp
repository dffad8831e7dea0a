// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/cholesky.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <system_error>
#include <thread>
#include <vector>

#include "tps/lapack.h"

namespace workspan {
namespace {

// The threads of one factorisation. The caller is part 0; each of the others waits for the
// next phase spinning (with yield): a phase lasts from tens of microseconds to milliseconds,
// and the team lives for one factorisation only.
class Team {
 public:
  explicit Team(int threads) {
    for (int t = 1; t < threads; ++t) {
      try {
        workers_.emplace_back([this, t] { work(t); });
      } catch (const std::system_error&) {
        break;  // the system refuses a thread: fewer parts
      }
    }
  }
  ~Team() {
    stop_.store(true, std::memory_order_release);
    for (std::thread& w : workers_) w.join();
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int size() const { return int(workers_.size()) + 1; }

  /// part(t) for every t in [0, size()), t = 0 on the caller; returns when all are done.
  void run(const std::function<void(int)>& part) {
    job_ = &part;
    busy_.store(int(workers_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    part(0);
    while (busy_.load(std::memory_order_acquire) > 0) std::this_thread::yield();
  }

 private:
  void work(int t) {
    unsigned seen = 0;
    for (;;) {
      unsigned g;
      while ((g = generation_.load(std::memory_order_acquire)) == seen) {
        if (stop_.load(std::memory_order_acquire)) return;
        std::this_thread::yield();
      }
      seen = g;
      (*job_)(t);
      busy_.fetch_sub(1, std::memory_order_acq_rel);
    }
  }

  const std::function<void(int)>* job_ = nullptr;
  std::atomic<unsigned> generation_{0};
  std::atomic<int> busy_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;  // last: started once the rest is initialised
};

// Boundaries 0 = c_0 <= ... <= c_parts = n of column ranges of equal work, the work of column
// c growing as c (an upper triangle: `rising`) or as n - c (a lower one).
int split(int n, int t, int parts, bool rising) {
  const double f = double(t) / double(parts);
  const double c = rising ? double(n) * std::sqrt(f) : double(n) * (1.0 - std::sqrt(1.0 - f));
  return std::clamp(int(std::lround(c)), 0, n);
}

// Below two blocks the blocks gain nothing: LAPACK's potrf as it is (the maps' hundred
// landmarks then keep the bits they had before the blocks).
bool small(int m) {
  return m < 2 * kCholeskyBlock;
}

// At most one thread per 96 columns: narrower parts cost more in calls than they share.
int team_threads(int m, int threads) {
  return std::clamp(m / 96, 1, std::max(threads, 1));
}

}  // namespace

int blocked_cholesky_upper(float* A, int m, int lda, int threads) {
  const Lapack& L = lapack();
  int info = 0;
  if (small(m)) {
    L.spotrf("U", &m, A, &lda, &info, 1);
    return info;
  }
  const OneBlasThread one;
  Team team(team_threads(m, threads));
  const int parts = team.size();
  const float plus = 1.0f, minus = -1.0f;
  for (int k = 0; k < m; k += kCholeskyBlock) {
    int b = std::min(kCholeskyBlock, m - k);
    const int rest = m - k - b;
    float* D = A + k + std::size_t(k) * std::size_t(lda);  // the diagonal block, b by b
    L.spotrf("U", &b, D, &lda, &info, 1);
    if (info != 0) return k + info;
    if (rest == 0) break;
    float* P = D + std::size_t(b) * std::size_t(lda);  // the panel beside it, b by rest
    float* C = P + b;                                  // the trailing triangle, rest by rest
    // P <- D^-T P, its columns in parts.
    team.run([&](int t) {
      const int c0 = int(std::int64_t(rest) * t / parts);
      int w = int(std::int64_t(rest) * (t + 1) / parts) - c0;
      if (w > 0)
        L.strsm("L", "U", "T", "N", &b, &w, &plus, D, &lda, P + std::size_t(c0) * lda, &lda, 1, 1,
                1, 1);
    });
    // C <- C - P^T P on its upper triangle, columns [c0, c1) per part: the rows above c0 by
    // gemm, the diagonal block by syrk.
    team.run([&](int t) {
      int c0 = split(rest, t, parts, true);
      int w = split(rest, t + 1, parts, true) - c0;
      if (w <= 0) return;
      float* Pc = P + std::size_t(c0) * lda;
      float* Cc = C + std::size_t(c0) * lda;
      if (c0 > 0) L.sgemm("T", "N", &c0, &w, &b, &minus, P, &lda, Pc, &lda, &plus, Cc, &lda, 1, 1);
      L.ssyrk("U", "T", &w, &b, &minus, Pc, &lda, &plus, Cc + c0, &lda, 1, 1);
    });
  }
  return 0;
}

int blocked_cholesky_lower(double* A, int m, int lda, int threads) {
  const Lapack& L = lapack();
  int info = 0;
  if (small(m)) {
    L.dpotrf("L", &m, A, &lda, &info, 1);
    return info;
  }
  const OneBlasThread one;
  Team team(team_threads(m, threads));
  const int parts = team.size();
  const double plus = 1.0, minus = -1.0;
  for (int k = 0; k < m; k += kCholeskyBlock) {
    int b = std::min(kCholeskyBlock, m - k);
    const int rest = m - k - b;
    double* D = A + k + std::size_t(k) * std::size_t(lda);  // the diagonal block, b by b
    L.dpotrf("L", &b, D, &lda, &info, 1);
    if (info != 0) return k + info;
    if (rest == 0) break;
    double* P = D + b;                                  // the panel below it, rest by b
    double* C = P + std::size_t(b) * std::size_t(lda);  // the trailing triangle, rest by rest
    // P <- P D^-T, its rows in parts.
    team.run([&](int t) {
      const int r0 = int(std::int64_t(rest) * t / parts);
      int h = int(std::int64_t(rest) * (t + 1) / parts) - r0;
      if (h > 0) L.dtrsm("R", "L", "T", "N", &h, &b, &plus, D, &lda, P + r0, &lda, 1, 1, 1, 1);
    });
    // C <- C - P P^T on its lower triangle, columns [c0, c1) per part: the diagonal block by
    // syrk, the rows below c1 by gemm.
    team.run([&](int t) {
      int c0 = split(rest, t, parts, false);
      const int c1 = split(rest, t + 1, parts, false);
      int w = c1 - c0, below = rest - c1;
      if (w <= 0) return;
      double* Cc = C + std::size_t(c0) * lda;
      L.dsyrk("L", "N", &w, &b, &minus, P + c0, &lda, &plus, Cc + c0, &lda, 1, 1);
      if (below > 0)
        L.dgemm("N", "T", &below, &w, &b, &minus, P + c1, &lda, P + c0, &lda, &plus, Cc + c1, &lda,
                1, 1);
    });
  }
  return 0;
}

}  // namespace workspan
