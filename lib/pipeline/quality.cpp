// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline/quality.h"

#include <cassert>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/parallel.h"
#include "common/quantile.h"
#include "common/threads.h"
#include "mapping/clamp.h"
#include "mesh/exact/measures.h"

namespace workspan {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr int kMinGrid = 40;
constexpr int kMaxGrid = 256;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Eigen::Matrix3d jacobian_row(const Eigen::MatrixXd& J, Eigen::Index i) {
  Eigen::Matrix3d j;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) j(r, c) = J(i, 3 * r + c);
  return j;
}

/// sigma_max / sigma_min of J: the two largest singular values from the eigenvalues of J^T J
/// (accurate), the smallest as |det| / (sigma_max sigma_mid), which keeps its relative accuracy
/// where J^T J's smallest eigenvalue would drown in rounding.
double anisotropy(const Eigen::Matrix3d& J, double det) {
  if (!J.allFinite() || !std::isfinite(det)) return kInf;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(J.transpose() * J, Eigen::EigenvaluesOnly);
  const double s_max = std::sqrt(std::max(es.eigenvalues()(2), 0.0));
  const double s_mid = std::sqrt(std::max(es.eigenvalues()(1), 0.0));
  const double s_min = s_max * s_mid > 0.0 ? std::abs(det) / (s_max * s_mid) : 0.0;
  return s_min > 0.0 ? s_max / std::min(s_min, s_mid) : kInf;
}

/// det dg/dx and anisotropy at every row of P, from its Jacobians J (#P by 9, row-major).
FoldSummary summarise_folds(const Eigen::MatrixX3d& P, const Eigen::MatrixXd& J,
                            double volume_change) {
  FoldSummary s;
  s.points = P.rows();
  if (P.rows() == 0) return s;
  std::vector<double> det(static_cast<std::size_t>(P.rows()));
  std::vector<double> aniso(det.size());
  parallel_for_rows(P.rows(), 200.0 * double(P.rows()), [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i) {
      const Eigen::Matrix3d j = jacobian_row(J, i);
      const double d = j.determinant();
      det[static_cast<std::size_t>(i)] = d;
      aniso[static_cast<std::size_t>(i)] = anisotropy(j, d);
    }
  });
  Eigen::Index worst = 0;
  // A non-finite det ranks below every finite one: -inf for the percentiles and the worst.
  const auto ranked = [](double d) { return std::isfinite(d) ? d : -kInf; };
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double d = det[static_cast<std::size_t>(i)];
    if (!(d > 0.0) || !std::isfinite(d)) ++s.folded;
    if (ranked(d) < ranked(det[static_cast<std::size_t>(worst)])) worst = i;
  }
  s.fraction = double(s.folded) / double(s.points);
  s.worst_point = P.row(worst).transpose();
  s.worst_det = det[static_cast<std::size_t>(worst)];
  s.min_det_rel = s.worst_det / volume_change;
  for (double& d : det) d = ranked(d) / volume_change;
  s.p1_det_rel = quantile(det, 0.01);
  s.anisotropy_p50 = quantile(aniso, 0.50);
  s.anisotropy_p99 = quantile(aniso, 0.99);
  s.anisotropy_max = *std::max_element(aniso.begin(), aniso.end());
  return s;
}

/// p99.9 over consecutive rows of |J_k+1 - J_k|_F / |J_k|_F (inf where that is not finite),
/// over the steps no longer than jump_factor times the 90th percentile of |x_k+1 - x_k|;
/// `skipped` counts the others.
double smoothness(const Eigen::MatrixXd& J, const Eigen::MatrixX3d& X, double jump_factor,
                  Eigen::Index& skipped) {
  skipped = 0;
  if (J.rows() < 2) return kNaN;
  std::vector<double> step(static_cast<std::size_t>(J.rows() - 1));
  for (Eigen::Index k = 0; k + 1 < J.rows(); ++k)
    step[static_cast<std::size_t>(k)] = (X.row(k + 1) - X.row(k)).norm();
  std::vector<double> reordered = step;  // quantile reorders its argument
  const double longest = jump_factor * quantile(reordered, 0.90);
  std::vector<double> change;
  change.reserve(step.size());
  for (Eigen::Index k = 0; k + 1 < J.rows(); ++k) {
    if (!(step[static_cast<std::size_t>(k)] <= longest)) {
      ++skipped;
      continue;
    }
    const double c = (J.row(k + 1) - J.row(k)).norm() / J.row(k).norm();
    change.push_back(std::isfinite(c) ? c : kInf);
  }
  return change.empty() ? kNaN : quantile(change, 0.999);
}

/// Signed distance of every row of P to the boundary (negative inside), on all cores; inf for
/// a row that is not finite (it is nowhere, so outside). Each search starts from the face the
/// row before found (MeshQuery::signed_distance with a hint): the rows here are mostly near
/// each other in turn (a recording, a refined mesh's vertices).
/// The rows of P in the order of a Z-order curve over their box (10 bits an axis; non-finite
/// rows last), so that each point lies near the one before it.
std::vector<Eigen::Index> z_order(const Eigen::MatrixX3d& P) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d scale = (1023.0 / (hi - lo).array().max(1e-300)).matrix();
  std::vector<std::pair<std::uint32_t, Eigen::Index>> key(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    std::uint32_t code = 0xFFFFFFFFu;  // not finite: last
    if (const Eigen::Vector3d p = P.row(i).transpose(); p.allFinite()) {
      code = 0;
      for (int axis = 0; axis < 3; ++axis) {
        const auto q =
            static_cast<std::uint32_t>(std::clamp((p[axis] - lo[axis]) * scale[axis], 0.0, 1023.0));
        for (int bit = 0; bit < 10; ++bit) code |= ((q >> bit) & 1u) << (3 * bit + axis);
      }
    }
    key[static_cast<std::size_t>(i)] = {code, i};
  }
  std::sort(key.begin(), key.end());
  std::vector<Eigen::Index> order(key.size());
  for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

/// Signed distances of the rows of P to `boundary`. Each point's search starts from the face
/// the point before it found (MeshQuery::signed_distance with a hint: the same distance, bit
/// for bit, whatever the hint). Against a fine mesh (more than 16384 faces) and from 4096
/// rows they are visited along a Z-order curve, so that the point before is near and the
/// parts of the hierarchy it read are still in the cache: the surface samples of the slave
/// boundary come in random order, and searching g(master boundary) for them took a third
/// longer so. Against a coarse mesh the order is kept (the recording's samples come in time
/// order already, and sorting costs more than it saves).
std::vector<double> signed_distances(const MeshQuery& boundary, const Eigen::MatrixX3d& P) {
  std::vector<double> d(static_cast<std::size_t>(P.rows()));
  std::vector<Eigen::Index> order;
  if (P.rows() >= 4096 && boundary.mesh().F.rows() > 16384) order = z_order(P);
  parallel_for_rows(P.rows(), 2000.0 * double(P.rows()), [&](Eigen::Index begin, Eigen::Index end) {
    int hint = -1;
    for (Eigen::Index k = begin; k < end; ++k) {
      const Eigen::Index i = order.empty() ? k : order[static_cast<std::size_t>(k)];
      const Eigen::Vector3d p = P.row(i).transpose();
      d[static_cast<std::size_t>(i)] = p.allFinite() ? boundary.signed_distance(p, hint) : kInf;
    }
  });
  return d;
}

double fraction_at_most_zero(const std::vector<double>& d) {
  if (d.empty()) return kNaN;
  const auto n = std::count_if(d.begin(), d.end(), [](double v) { return v <= 0.0; });
  return double(n) / double(d.size());
}

/// A grid of n^3 cells over a box: centre of cell (i, j, k) = lo + (i + 0.5, j + 0.5, k + 0.5) h,
/// stored x fastest.
struct Grid {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), h = Eigen::Vector3d::Ones();
  int n = 0;
  Eigen::Index cells() const { return Eigen::Index(n) * n * n; }
  Eigen::Index index(int i, int j, int k) const { return (Eigen::Index(k) * n + j) * n + i; }
  Eigen::Vector3d centre(int i, int j, int k) const {
    return lo + Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5).cwiseProduct(h);
  }
};

Grid box_grid(const Eigen::MatrixX3d& V, int n) {
  Grid g;
  g.lo = V.colwise().minCoeff().transpose();
  g.h = (V.colwise().maxCoeff().transpose() - g.lo) / double(n);
  g.n = n;
  return g;
}

/// The sign of orient2d(a, b, p) = (b - a) x (p - a) for the canonical edge a -> b, where a zero
/// is decided as for the point moved by (e, e^2), e -> 0: a consistent tie rule, so a column
/// through an edge or a vertex crosses the surface as a column beside it would.
int edge_side(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double px, double py, double& e) {
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  e = dx * (py - a.y()) - dy * (px - a.x());
  if (e != 0.0) return e > 0.0 ? 1 : -1;
  if (dy != 0.0) return dy < 0.0 ? 1 : -1;
  return dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
}

/// Inside flags of every cell centre of `grid` for the closed mesh: one ray along z per column,
/// the crossings of the faces over the column's (x, y) with their orientation, and a cell
/// inside where the winding number below it is not zero (or it lies on a crossing). Each edge's
/// side is computed once per column from its vertices in index order, so the two faces of an
/// edge agree; a column whose crossings do not balance (rounding) is decided by inside(), on
/// `query` when it is not null (prepared on `mesh`), else on a query built for those cells.
std::vector<char> inside_cells(const TriangleMesh& mesh, const Grid& grid,
                               const MeshQuery* query = nullptr) {
  struct Crossing {
    double z;
    int sign;  // +1: the face looks up (the ray leaves), -1: it looks down (the ray enters)
  };
  const int n = grid.n;
  using Columns = std::vector<std::vector<Crossing>>;  // n * n columns, x fastest
  // Columns whose centre may lie over [lo, hi] on one axis, one more each side (the edge test
  // decides); clamped in double first, so a far-away face cannot overflow the int.
  const auto column_range = [&](double lo, double hi, int axis, int& first, int& last) {
    const auto column = [&](double x) {
      return std::clamp((x - grid.lo[axis]) / grid.h[axis] - 0.5, -1.0, double(n));
    };
    first = std::max(0, int(std::floor(column(lo))));
    last = std::min(n - 1, int(std::ceil(column(hi))));
  };
  // The crossings of the faces [first, last) into `columns`, face by face.
  const auto cross = [&](Eigen::Index first, Eigen::Index last, Columns& columns) {
    for (Eigen::Index f = first; f < last; ++f) {
      const int v[3] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k) p[k] = mesh.V.row(v[k]).transpose();
      const Eigen::Vector3d lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]);
      const Eigen::Vector3d hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
      int i0, i1, j0, j1;
      column_range(lo.x(), hi.x(), 0, i0, i1);
      column_range(lo.y(), hi.y(), 1, j0, j1);
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          const Eigen::Vector3d c = grid.centre(i, j, 0);
          // Edge k runs p[k] -> p[k+1]; e[k] is twice the signed area (p[k], p[k+1], c), the
          // barycentric weight of the opposite vertex p[k+2].
          double e[3];
          int side = 0;
          bool hit = true;
          for (int k = 0; k < 3 && hit; ++k) {
            const int a = v[k], b = v[(k + 1) % 3];
            const int s = a < b ? edge_side(p[k], p[(k + 1) % 3], c.x(), c.y(), e[k])
                                : -edge_side(p[(k + 1) % 3], p[k], c.x(), c.y(), e[k]);
            if (a > b) e[k] = -e[k];
            if (s == 0 || (side != 0 && s != side)) hit = false;
            side = s;
          }
          if (!hit) continue;
          const double sum = e[0] + e[1] + e[2];
          const double z =
              sum != 0.0 ? (e[1] * p[0].z() + e[2] * p[1].z() + e[0] * p[2].z()) / sum : p[0].z();
          columns[static_cast<std::size_t>(j) * n + i].push_back({z, side});
        }
      }
    }
  };
  // One run of faces per thread, each into its own columns, joined in face order: every column
  // lists its crossings in the order one pass over the faces would.
  const Eigen::Index nf = mesh.F.rows();
  const auto parts = static_cast<Eigen::Index>(std::max(1, thread_count()));
  std::vector<Columns> part(static_cast<std::size_t>(parts),
                            Columns(static_cast<std::size_t>(n) * n));
  parallel_for_rows(parts, 100.0 * double(nf), [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index t = begin; t < end; ++t)
      cross(t * nf / parts, (t + 1) * nf / parts, part[static_cast<std::size_t>(t)]);
  });
  Columns& columns = part[0];
  for (std::size_t t = 1; t < part.size(); ++t) {
    for (std::size_t c = 0; c < columns.size(); ++c)
      columns[c].insert(columns[c].end(), part[t][c].begin(), part[t][c].end());
  }
  std::vector<char> in(static_cast<std::size_t>(grid.cells()), 0);
  std::vector<Eigen::Index> unsure;  // cells of columns whose crossings do not balance
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      auto& col = columns[static_cast<std::size_t>(j) * n + i];
      int total = 0;
      for (const Crossing& x : col) total += x.sign;
      if (total != 0) {
        for (int k = 0; k < n; ++k) unsure.push_back(grid.index(i, j, k));
        continue;
      }
      std::sort(col.begin(), col.end(),
                [](const Crossing& a, const Crossing& b) { return a.z < b.z; });
      std::size_t next = 0;
      int winding = 0;
      for (int k = 0; k < n; ++k) {
        const double z = grid.centre(i, j, k).z();
        while (next < col.size() && col[next].z < z) winding -= col[next++].sign;
        in[static_cast<std::size_t>(grid.index(i, j, k))] =
            winding != 0 || (next < col.size() && col[next].z == z);
      }
    }
  }
  if (!unsure.empty()) {
    Eigen::MatrixX3d P(static_cast<Eigen::Index>(unsure.size()), 3);
    for (std::size_t r = 0; r < unsure.size(); ++r) {
      const Eigen::Index c = unsure[r];
      P.row(Eigen::Index(r)) =
          grid.centre(int(c % n), int(c / n % n), int(c / (Eigen::Index(n) * n))).transpose();
    }
    const std::vector<bool> exact = query ? inside(*query, P) : inside(mesh, P);
    for (std::size_t r = 0; r < unsure.size(); ++r)
      in[static_cast<std::size_t>(unsure[r])] = exact[r];
  }
  return in;
}

/// Largest and mean distance from the surface of A to the surface `b`, over surface_samples(A)
/// (the mean over the area samples only, which are uniform). `vertex_distances`, when not
/// empty, holds the (signed) distances of A's vertices to b, already known.
std::pair<double, double> one_sided(const TriangleMesh& A, const MeshQuery& b, int samples,
                                    const std::vector<double>& vertex_distances = {}) {
  const Eigen::MatrixX3d S = surface_samples(A, samples);
  const Eigen::Index nv = A.V.rows();
  std::vector<double> d;
  if (!vertex_distances.empty()) {
    d = vertex_distances;
    const std::vector<double> more = signed_distances(b, S.bottomRows(S.rows() - nv));
    d.insert(d.end(), more.begin(), more.end());
  } else {
    d = signed_distances(b, S);
  }
  for (double& x : d) x = std::abs(x);
  const auto first = d.begin() + (S.rows() > nv ? nv : 0);
  const double mean = std::accumulate(first, d.end(), 0.0) / double(d.end() - first);
  return {*std::max_element(d.begin(), d.end()), mean};
}

/// Median and p99 of `count` one-point evaluations at master samples (microseconds): spread
/// over the recording (each call in another part of the workspace), and at `count`
/// consecutive samples from the middle of it, as a 1 kHz loop calls it. Each pass runs
/// kTimingRounds times and each quantile is the smallest of its rounds: one pass lasts about a
/// millisecond, and a stall of a shared machine as long (bench/replay counts them) slowed a
/// whole pass several times over in one run of tab_map; what the loop loses to such stalls is
/// the replay's to measure, not the evaluation's cost.
constexpr int kTimingRounds = 3;

void time_evaluations(const Mapping& g, const Eigen::MatrixX3d& X, int count, MapQuality& q) {
  if (count <= 0 || X.rows() == 0) return;
  Eigen::Vector3d y, sink = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J;
  const auto time_rows = [&](auto row_of) {
    std::vector<double> us(static_cast<std::size_t>(count));
    for (int w = 0; w < 16; ++w) g.evaluate(X.row(row_of(0)).transpose(), y, J);  // warm up
    for (int t = 0; t < count; ++t) {
      const Eigen::Vector3d x = X.row(row_of(t)).transpose();
      const auto start = Clock::now();
      g.evaluate(x, y, J);
      us[static_cast<std::size_t>(t)] =
          std::chrono::duration<double, std::micro>(Clock::now() - start).count();
      sink += y + J.col(0);  // keeps the calls from being optimised away
    }
    return us;
  };
  const Eigen::Index first = std::max<Eigen::Index>(0, (X.rows() - count) / 2);
  const auto keep_smallest = [](double& kept, double v) { kept = std::min(kept, v); };
  q.eval_p50_us = q.eval_p99_us = q.eval_p50_in_order_us = q.eval_p99_in_order_us =
      std::numeric_limits<double>::infinity();
  for (int round = 0; round < kTimingRounds; ++round) {
    std::vector<double> spread =
        time_rows([&](int t) { return Eigen::Index(t) * X.rows() / count; });
    std::vector<double> in_order =
        time_rows([&](int t) { return std::min<Eigen::Index>(first + t, X.rows() - 1); });
    keep_smallest(q.eval_p50_us, quantile(spread, 0.50));
    keep_smallest(q.eval_p99_us, quantile(spread, 0.99));
    keep_smallest(q.eval_p50_in_order_us, quantile(in_order, 0.50));
    keep_smallest(q.eval_p99_in_order_us, quantile(in_order, 0.99));
  }
  volatile double keep = sink.sum();
  (void)keep;
}

void check_boundary(const TriangleMesh& mesh, const char* which) {
  if (mesh.V.rows() == 0 || mesh.F.rows() == 0) {
    throw InputError(std::string("the ") + which +
                     " boundary is empty; give a closed outward triangle mesh");
  }
  if (!mesh.V.allFinite()) {
    throw InputError(std::string("the ") + which +
                     " boundary has NaN or Inf vertices; give a closed outward triangle mesh");
  }
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows()) {
    throw InputError(std::string("the ") + which +
                     " boundary has a face index outside its vertex list; give a closed mesh");
  }
  const double v = volume(mesh);
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw InputError(std::string("the ") + which + " boundary encloses a volume of " +
                     format_g(v, 4) +
                     " m^3, not > 0; give a closed outward-oriented mesh (check_mesh says why)");
  }
}

json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json fold_json(const FoldSummary& s) {
  return {{"points", s.points},
          {"folded", s.folded},
          {"fraction", finite_or_null(s.fraction)},
          {"worst_point_m",
           {finite_or_null(s.worst_point.x()), finite_or_null(s.worst_point.y()),
            finite_or_null(s.worst_point.z())}},
          {"worst_det", finite_or_null(s.worst_det)},
          {"min_det_rel", finite_or_null(s.min_det_rel)},
          {"p1_det_rel", finite_or_null(s.p1_det_rel)},
          {"anisotropy_p50", finite_or_null(s.anisotropy_p50)},
          {"anisotropy_p99", finite_or_null(s.anisotropy_p99)},
          {"anisotropy_max", finite_or_null(s.anisotropy_max)}};
}

/// "12.3 % of the 4000 master samples", or "none of the 0 ..." when there are none.
std::string share(const FoldSummary& s, const std::string& what) {
  const std::string of = " of the " + std::to_string(s.points) + " " + what;
  if (s.points == 0) return "none" + of;
  return format_percent(s.fraction) + of;
}

}  // namespace

namespace {

/// grid_inside, with `query` (prepared on `boundary`, or null) for inside_cells.
Eigen::MatrixX3d inside_centres(const TriangleMesh& boundary, const MeshQuery* query, int cells) {
  const Grid grid = box_grid(boundary.V, cells);
  const std::vector<char> in = inside_cells(boundary, grid, query);
  Eigen::MatrixX3d G(std::count(in.begin(), in.end(), 1), 3);
  Eigen::Index r = 0;
  for (int k = 0; k < cells; ++k)
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i)
        if (in[static_cast<std::size_t>(grid.index(i, j, k))]) G.row(r++) = grid.centre(i, j, k);
  return G;
}

}  // namespace

Eigen::MatrixX3d grid_inside(const TriangleMesh& boundary, int cells) {
  return inside_centres(boundary, nullptr, cells);
}

Eigen::MatrixX3d grid_inside(const MeshQuery& boundary, int cells) {
  if (!boundary.closed()) {
    throw InputError(
        "grid_inside: the boundary's query was prepared for an open mesh; prepare "
        "it closed");
  }
  return inside_centres(boundary.mesh(), &boundary, cells);
}

namespace {

/// measure_map on `slave_boundary`, through `prepared` when it is not null (its mesh is
/// slave_boundary), else through a query built where the checks before it have passed.
MapQuality measure(const Mapping& g, const TriangleMesh& master_boundary,
                   const TriangleMesh& slave_boundary, const MeshQuery* prepared,
                   const Eigen::MatrixX3d& master_samples, const QualityOptions& options,
                   const Eigen::MatrixX3d* master_image, const SampleImage* sample_image) {
  const auto start = Clock::now();
  if (options.grid < kMinGrid || options.grid > kMaxGrid) {
    throw InputError("quality grid = " + std::to_string(options.grid) +
                     " cells per axis is out of range; use " + std::to_string(kMinGrid) + " to " +
                     std::to_string(kMaxGrid) + " (at least 40^3 cells)");
  }
  if (!(options.sample_rate > 0.0) || !std::isfinite(options.sample_rate)) {
    throw InputError("sample rate = " + format_g(options.sample_rate, 4) +
                     " Hz is not a positive number; give the master samples' rate (e.g. 1000)");
  }
  if (!(options.jump_factor > 1.0) || !std::isfinite(options.jump_factor)) {
    throw InputError(
        "jump factor = " + format_g(options.jump_factor, 4) +
        " is not a number > 1; give how many times the usual step a jump is (e.g. 10)");
  }
  if (options.timing_points < 0) {
    throw InputError("timing points = " + std::to_string(options.timing_points) +
                     " is negative; use 0 (no timing) or more");
  }
  if (options.surface_samples < 0) {
    throw InputError("surface samples = " + std::to_string(options.surface_samples) +
                     " is negative; use 0 (vertices only) or more (default 20000)");
  }
  if (!master_samples.allFinite()) {
    throw InputError("the master samples hold NaN or Inf; filter them out before measuring");
  }
  check_boundary(master_boundary, "master");
  check_boundary(slave_boundary, "slave");

  MapQuality q;
  // Timed first, on one thread, while no other work runs.
  time_evaluations(g, master_samples, options.timing_points, q);

  q.volume_change = volume(slave_boundary) / volume(master_boundary);
  std::optional<BoundaryClamp> built;
  if (prepared == nullptr) built.emplace(slave_boundary);
  const MeshQuery& slave = prepared ? *prepared : *built;  // every query against the slave

  // Folds, at the samples and on the grid inside the master boundary.
  assert(!sample_image || (sample_image->values.rows() == master_samples.rows() &&
                           sample_image->jacobians.rows() == master_samples.rows()));
  SampleImage evaluated;  // g at the samples, for the boundary match below
  if (!sample_image) g.evaluate(master_samples, evaluated.values, evaluated.jacobians);
  const Eigen::MatrixX3d& mapped_samples = sample_image ? sample_image->values : evaluated.values;
  const Eigen::MatrixXd& JX = sample_image ? sample_image->jacobians : evaluated.jacobians;
  q.samples = summarise_folds(master_samples, JX, q.volume_change);
  q.smoothness_p999 = smoothness(JX, master_samples, options.jump_factor, q.smoothness_skipped);
  q.smoothness_p999_per_s = q.smoothness_p999 * options.sample_rate;
  q.sample_rate = options.sample_rate;
  q.grid_cells = Eigen::Index(options.grid) * options.grid * options.grid;
  const Eigen::MatrixX3d G = grid_inside(master_boundary, options.grid);
  q.grid = summarise_folds(G, g.evaluate_jacobians(G), q.volume_change);

  // The landmarks and the mapped samples.
  if (g.source().rows() > 0) q.max_residual = g.landmark_residuals().rowwise().norm().maxCoeff();
  if (master_samples.rows() > 0) {
    const std::vector<double> d = signed_distances(slave, mapped_samples);
    q.samples_inside = fraction_at_most_zero(d);
    q.max_outside = std::max(0.0, *std::max_element(d.begin(), d.end()));
  }

  // The mapped master boundary against the slave boundary.
  assert(!master_image || master_image->rows() == master_boundary.V.rows());
  const TriangleMesh mapped{master_image ? *master_image : g.evaluate(master_boundary.V),
                            master_boundary.F};
  const std::vector<double> vertex_distances = signed_distances(slave, mapped.V);
  q.boundary_inside = fraction_at_most_zero(vertex_distances);
  if (mapped.V.allFinite()) {
    q.volume_ratio = volume(mapped) / volume(slave_boundary);
    std::optional<BoundaryClamp> image;
    try {
      image.emplace(mapped);
    } catch (const InputError&) {
      throw InputError(
          "the master boundary is not a closed manifold mesh; give a closed outward boundary "
          "(e.g. " +
          param("boundary.method") + " alpha-wrap)");
    }
    const auto [to_slave, to_slave_mean] =
        one_sided(mapped, slave, options.surface_samples, vertex_distances);
    const auto [to_image, to_image_mean] =
        one_sided(slave_boundary, *image, options.surface_samples);
    q.hausdorff = std::max(to_slave, to_image);
    q.mean_distance = 0.5 * (to_slave_mean + to_image_mean);
    // Reach: cells of one grid over the slave boundary's box, inside both.
    const Grid grid = box_grid(slave_boundary.V, options.grid);
    const std::vector<char> in_slave = inside_cells(slave_boundary, grid, &slave);
    const std::vector<char> in_image = inside_cells(mapped, grid, &*image);
    Eigen::Index object = 0, reached = 0;
    for (std::size_t c = 0; c < in_slave.size(); ++c) {
      object += in_slave[c];
      reached += in_slave[c] && in_image[c];
    }
    if (object > 0) q.reach = double(reached) / double(object);
  } else {
    q.hausdorff = kInf;
    q.mean_distance = kInf;
  }
  q.seconds = seconds_since(start);
  return q;
}

}  // namespace

MapQuality measure_map(const Mapping& g, const TriangleMesh& master_boundary,
                       const TriangleMesh& slave_boundary, const Eigen::MatrixX3d& master_samples,
                       const QualityOptions& options, const Eigen::MatrixX3d* master_image,
                       const SampleImage* sample_image) {
  return measure(g, master_boundary, slave_boundary, nullptr, master_samples, options, master_image,
                 sample_image);
}

MapQuality measure_map(const Mapping& g, const TriangleMesh& master_boundary,
                       const MeshQuery& slave, const Eigen::MatrixX3d& master_samples,
                       const QualityOptions& options, const Eigen::MatrixX3d* master_image,
                       const SampleImage* sample_image) {
  if (!slave.closed()) {
    throw InputError("the slave boundary's query was prepared for an open mesh; prepare it closed");
  }
  return measure(g, master_boundary, slave.mesh(), &slave, master_samples, options, master_image,
                 sample_image);
}

double trajectory_smoothness(const Mapping& g, const Eigen::MatrixX3d& master_samples,
                             const QualityOptions& options, SampleImage* image) {
  SampleImage local;
  SampleImage& out = image ? *image : local;
  g.evaluate(master_samples, out.values, out.jacobians);
  Eigen::Index skipped = 0;
  return smoothness(out.jacobians, master_samples, options.jump_factor, skipped);
}

bool folds(const MapQuality& quality) {
  return quality.samples.folded > 0 || quality.grid.folded > 0;
}

std::string map_quality_json(const MapQuality& q) {
  const json j = {{"samples", fold_json(q.samples)},
                  {"grid", fold_json(q.grid)},
                  {"grid_cells", q.grid_cells},
                  {"volume_change", finite_or_null(q.volume_change)},
                  {"max_residual_m", finite_or_null(q.max_residual)},
                  {"samples_inside", finite_or_null(q.samples_inside)},
                  {"max_outside_m", finite_or_null(q.max_outside)},
                  {"boundary_inside", finite_or_null(q.boundary_inside)},
                  {"volume_ratio", finite_or_null(q.volume_ratio)},
                  {"hausdorff_m", finite_or_null(q.hausdorff)},
                  {"mean_distance_m", finite_or_null(q.mean_distance)},
                  {"reach", finite_or_null(q.reach)},
                  {"smoothness_p999", finite_or_null(q.smoothness_p999)},
                  {"smoothness_p999_per_s", finite_or_null(q.smoothness_p999_per_s)},
                  {"sample_rate_hz", finite_or_null(q.sample_rate)},
                  {"smoothness_skipped_steps", q.smoothness_skipped},
                  {"eval_p50_us", finite_or_null(q.eval_p50_us)},
                  {"eval_p99_us", finite_or_null(q.eval_p99_us)},
                  {"eval_p50_in_order_us", finite_or_null(q.eval_p50_in_order_us)},
                  {"eval_p99_in_order_us", finite_or_null(q.eval_p99_in_order_us)},
                  {"seconds", finite_or_null(q.seconds)}};
  return j.dump();
}

std::string fold_message(const MapQuality& q) {
  const std::string samples = share(q.samples, "master samples");
  const std::string grid = share(q.grid, "grid points inside the master boundary");
  if (q.samples.points == 0 && q.grid.points == 0) {
    return "g was measured nowhere: " + samples + " and " + grid +
           "; give master samples or a master boundary that holds grid cells";
  }
  // The worse of the two worst points (a non-finite det is the worst).
  const auto ranked = [](double d) { return std::isfinite(d) ? d : -kInf; };
  const bool on_grid =
      q.samples.points == 0 ||
      (q.grid.points > 0 && ranked(q.grid.worst_det) < ranked(q.samples.worst_det));
  const FoldSummary& w = on_grid ? q.grid : q.samples;
  const std::string where = "(" + format_fixed(w.worst_point.x(), 4) + ", " +
                            format_fixed(w.worst_point.y(), 4) + ", " +
                            format_fixed(w.worst_point.z(), 4) + ") m";
  const std::string at = std::string(on_grid ? "grid point " : "master sample ") + where;
  const std::string det = "det dg/dx = " + format_g(w.worst_det, 4) + " (" +
                          format_g(w.min_det_rel, 4) + " x the average volume change " +
                          format_g(q.volume_change, 4) + ")";
  if (!folds(q)) {
    return "g folds nowhere (det dg/dx > 0) on the " + std::to_string(q.samples.points) +
           " master samples and the " + std::to_string(q.grid.points) +
           " grid points inside the master boundary; smallest " + det + " at " + at;
  }
  return "g folds (det dg/dx <= 0) on " + samples + " and " + grid + ", worst at " + at + " with " +
         det +
         ": a hand movement there drives the robot the mirrored way; use a fold-free model "
         "(radial or flow) or smooth the spline (" +
         param("spline.lambda") + ")";
}

}  // namespace workspan
