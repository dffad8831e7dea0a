// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/outliers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/parallel.h"
#include "preprocess/kdtree.h"
#include "preprocess/pcl_filter.h"

namespace workspan {

namespace {

// Elementary operations per k-d tree query, for parallel_for_rows's estimate: threads start
// from a few thousand points.
constexpr double kQueryWork = 50.0;

void check_statistical(const Eigen::Ref<const Eigen::MatrixX3d>& P, const StatisticalOptions& o) {
  if (o.k < 1 || o.k > kMaxFilterNeighbours) {
    throw InputError("statistical outlier removal: k = " + std::to_string(o.k) + "; use 1 to " +
                     std::to_string(kMaxFilterNeighbours) + " neighbours (2 is the default)");
  }
  if (!std::isfinite(o.std_ratio)) {
    throw InputError("statistical outlier removal: std_ratio must be a finite number");
  }
  if (P.rows() <= o.k) {
    throw InputError("statistical outlier removal: k = " + std::to_string(o.k) +
                     " needs more than " + std::to_string(o.k) + " points, the cloud has " +
                     std::to_string(P.rows()) + "; use a smaller k");
  }
  if (!P.allFinite())
    throw InputError("statistical outlier removal: a position is NaN or infinite");
}

}  // namespace

Eigen::VectorXd mean_neighbour_distances(const Eigen::Ref<const Eigen::MatrixX3d>& P, int k) {
  const KdTree3 tree(P);
  Eigen::VectorXd d(P.rows());
  // Rows whose squared distances left the range of a double: one that overflows (a distance
  // above 1.3e154 m) or, between two points that differ, underflows (below 1.5e-154 m) is no
  // distance, and the order of the neighbours found by them is no order.
  std::vector<char> out_of_range(static_cast<std::size_t>(P.rows()), 0);
  parallel_for_rows(
      P.rows(), kQueryWork * double(P.rows()), [&](Eigen::Index begin, Eigen::Index end) {
        std::vector<Eigen::Index> index(static_cast<std::size_t>(k + 1));
        std::vector<double> d2(static_cast<std::size_t>(k + 1));
        for (Eigen::Index i = begin; i < end; ++i) {
          const int found = tree.nearest(P.row(i).transpose(), k + 1, index.data(), d2.data());
          // Entry 0 is the point itself (or a duplicate of it, at the same distance 0), unless
          // the squares underflow: then another point at "distance 0" may come first, so entry
          // 0 is checked too (a cloud at 2^-664 m kept 2 points more than in metres).
          double sum = 0.0;
          for (int j = 0; j < found; ++j) {
            const double s = d2[static_cast<std::size_t>(j)];
            if (!(s <= std::numeric_limits<double>::max()) ||
                (s < std::numeric_limits<double>::min() &&
                 P.row(index[static_cast<std::size_t>(j)]) != P.row(i)))
              out_of_range[static_cast<std::size_t>(i)] = 1;
            if (j > 0) sum += std::sqrt(s);
          }
          d[i] = found > 1 ? sum / (found - 1) : 0.0;
        }
      });
  if (std::find(out_of_range.begin(), out_of_range.end(), 1) == out_of_range.end()) return d;
  // Those rows again, on the cloud scaled by a power of two that brings its largest coordinate
  // to [1, 2): exact, so a distance in range in both is the same bits, and the squares of a
  // cloud at 1e155 m or at 1e-300 m stay in range (the few rows of a spike at 1e200 m too).
  const int e = std::ilogb(P.cwiseAbs().maxCoeff());
  const Eigen::MatrixX3d S = P.unaryExpr([e](double x) { return std::ldexp(x, -e); });
  const KdTree3 scaled(S);
  parallel_for_rows(
      P.rows(), kQueryWork * double(P.rows()), [&](Eigen::Index begin, Eigen::Index end) {
        std::vector<Eigen::Index> index(static_cast<std::size_t>(k + 1));
        std::vector<double> d2(static_cast<std::size_t>(k + 1));
        for (Eigen::Index i = begin; i < end; ++i) {
          if (!out_of_range[static_cast<std::size_t>(i)]) continue;
          const int found = scaled.nearest(S.row(i).transpose(), k + 1, index.data(), d2.data());
          double sum = 0.0;
          for (int j = 1; j < found; ++j) sum += std::sqrt(d2[static_cast<std::size_t>(j)]);
          // inf where the distance itself exceeds a double (coordinates of +-1e308).
          d[i] = found > 1 ? std::ldexp(sum / (found - 1), e) : 0.0;
        }
      });
  return d;
}

FilterResult statistical_outlier_removal(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                                         const StatisticalOptions& o) {
  check_statistical(P, o);
  FilterResult r;
  r.report.step = "statistical";
  r.report.parameters = "k=" + std::to_string(o.k) + " std_ratio=" + format_g(o.std_ratio, 6);
  r.report.input_count = P.rows();
  if (o.backend == FilterBackend::Pcl) {
    r.kept = run_pcl_filter(kWorkspanPclStatistical, P, o.k, o.std_ratio);
    r.report.note = "PCL StatisticalOutlierRemoval";
  } else {
    const Eigen::VectorXd d = mean_neighbour_distances(P, o.k);
    // The same statistics as PCL: mean and sample standard deviation of the mean distances.
    double n = static_cast<double>(d.size());
    const double sum = d.sum();
    const double sq_sum = d.squaredNorm();
    double mean = sum / n;
    double deviation = std::sqrt(std::max(n > 1 ? (sq_sum - sum * sum / n) / (n - 1) : 0.0, 0.0));
    const double largest = d.maxCoeff();
    // Squares beyond the range of a double: their sums overflow (distances of 1e154 m), or
    // every distance is below 1e-140 m, where the squares lose their digits (below 1.5e-154 m
    // they are 0, and so is the deviation).
    if (!std::isfinite(sq_sum) || !std::isfinite(sum * sum) ||
        (largest > 0.0 && largest < 1e-140)) {
      // Two passes, scaled by a power of two near the largest finite distance, so that no
      // square leaves the range. A point whose distance exceeds a double (a spike at
      // +-1e308 m) is beyond any threshold, so it goes; the statistics are those of the others.
      n = 0.0;
      double top = 0.0;
      for (const double di : d)
        if (std::isfinite(di)) n += 1.0, top = std::max(top, di);
      if (!(2.0 * n > static_cast<double>(d.size()))) {
        // Not a spike: most of the cloud lies so far apart (coordinates of 1e308) that its
        // distances overflow, and no statistics are left to judge it by.
        throw InputError("statistical outlier removal: the distances between " +
                         std::to_string(d.size() - static_cast<std::size_t>(n)) + " of the " +
                         std::to_string(d.size()) +
                         " points and their neighbours overflow a double; give the coordinates "
                         "in metres");
      }
      const int e = top > 0.0 ? std::ilogb(top) : 0;
      double scaled_sum = 0.0;
      for (const double di : d)
        if (std::isfinite(di)) scaled_sum += std::ldexp(di, -e);
      const double scaled_mean = scaled_sum / n;
      double scaled_sq = 0.0;
      for (const double di : d) {
        if (!std::isfinite(di)) continue;
        const double t = std::ldexp(di, -e) - scaled_mean;
        scaled_sq += t * t;
      }
      mean = std::ldexp(scaled_mean, e);
      deviation = n > 1.0 ? std::ldexp(std::sqrt(scaled_sq / (n - 1.0)), e) : 0.0;
    }
    const double threshold = mean + o.std_ratio * deviation;
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      if (d[i] <= threshold && d[i] < std::numeric_limits<double>::infinity()) r.kept.push_back(i);
    }
    r.report.note =
        "mean distance " + format_g(mean, 3) + " m, threshold " + format_g(threshold, 3) + " m";
  }
  r.report.kept_count = static_cast<Eigen::Index>(r.kept.size());
  return r;
}

FilterResult radius_outlier_removal(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                                    const RadiusOptions& o) {
  if (!(o.radius > 0.0) || !std::isfinite(o.radius)) {
    throw InputError("radius outlier removal: radius = " + format_g(o.radius, 6) +
                     "; use a radius > 0 in metres (0.0015 is the default)");
  }
  if (o.min_neighbours < 1 || o.min_neighbours > kMaxFilterNeighbours) {
    throw InputError(
        "radius outlier removal: min_neighbours = " + std::to_string(o.min_neighbours) +
        "; use 1 to " + std::to_string(kMaxFilterNeighbours));
  }
  if (!P.allFinite()) throw InputError("radius outlier removal: a position is NaN or infinite");
  FilterResult r;
  r.report.step = "radius";
  r.report.parameters =
      "radius=" + format_g(o.radius, 6) + " min_neighbours=" + std::to_string(o.min_neighbours);
  r.report.input_count = P.rows();
  if (o.backend == FilterBackend::Pcl) {
    r.kept = run_pcl_filter(kWorkspanPclRadius, P, o.radius, o.min_neighbours);
    r.report.note = "PCL RadiusOutlierRemoval";
  } else {
    const KdTree3 tree(P);
    std::vector<char> keep(static_cast<std::size_t>(P.rows()), 0);
    const Eigen::Index need = o.min_neighbours + 1;  // the count includes the point itself
    parallel_for_rows(P.rows(), kQueryWork * double(P.rows()),
                      [&](Eigen::Index begin, Eigen::Index end) {
                        for (Eigen::Index i = begin; i < end; ++i) {
                          keep[static_cast<std::size_t>(i)] =
                              tree.count_within(P.row(i).transpose(), o.radius, need) >= need;
                        }
                      });
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (keep[static_cast<std::size_t>(i)]) r.kept.push_back(i);
    }
  }
  r.report.kept_count = static_cast<Eigen::Index>(r.kept.size());
  return r;
}

}  // namespace workspan
