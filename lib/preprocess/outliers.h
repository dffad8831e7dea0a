// SPDX-License-Identifier: GPL-3.0-or-later
// Outlier removal for demonstrations: what the paper names as future work (section V).
//
// A demonstration sampled at 1 kHz is a dense curve; a spike (a tracking glitch, a bump of
// the device) is a sample far from every other. Both filters keep the rows in order and
// return their indices, so columns such as t travel with the positions.
#pragma once

#include "preprocess/report.h"

namespace workspan {

/// Statistical outlier removal (PCL's StatisticalOutlierRemoval): for each point the mean
/// distance d_i to its k nearest other points; a point is removed when
/// d_i > mean(d) + std_ratio * stddev(d).
/// Defaults: chosen on simulated demonstrations with 1 % injected spikes (every scenario,
/// seeds 1 and 2; `workspan_bench_filters --defaults` writes the sweep): k = 2, std_ratio = 1
/// removed >= 97.3 % of the spikes and kept >= 99.99 % of the inliers in every one. Along a
/// 1 kHz trajectory an inlier's two nearest neighbours are its time neighbours (0.1-1 mm
/// away); a larger k pulls in other passes and hides spikes that land near the path. The
/// threshold is relative: on a recording WITHOUT outliers these defaults still remove up to
/// 19 % of the samples (those with the largest gaps, the fast movements); prefer the radius
/// filter when a recording may be clean. PCL's own defaults (k = 1, std_ratio = 0) remove
/// every point above the mean distance.
/// The most neighbours a filter step asks for per point (sor's K, ror's MIN): the work grows
/// with it for every point, and outliers are told apart by a handful.
inline constexpr int kMaxFilterNeighbours = 1000;

struct StatisticalOptions {
  int k = 2;               ///< neighbours per point (1 to kMaxFilterNeighbours, < #P)
  double std_ratio = 1.0;  ///< threshold in standard deviations above the mean (finite)
  FilterBackend backend = FilterBackend::Fast;
};

/// Radius outlier removal (PCL's RadiusOutlierRemoval): a point is removed when fewer than
/// min_neighbours other points lie within `radius` of it (distance <= radius, as PCL).
/// Defaults (same sweep): radius 1.5 mm, 2 neighbours removed >= 97.1 % of the spikes and
/// kept >= 99.97 % of the inliers, and removed nothing from the recordings without outliers.
/// The radius is absolute: it suits a hand-held device sampled at 1 kHz (a sample moves
/// 0.1-1 mm a millisecond); scale it with the sampling interval for other rates.
struct RadiusOptions {
  double radius = 0.0015;  ///< metres (> 0)
  int min_neighbours = 2;  ///< other points required within radius (1 to kMaxFilterNeighbours)
  FilterBackend backend = FilterBackend::Fast;
};

/// @param[in] P  #P by 3 positions (metres)
/// Throws InputError when k < 1 or k >= #P, or std_ratio is not finite.
FilterResult statistical_outlier_removal(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                                         const StatisticalOptions& options = {});

/// @param[in] P  #P by 3 positions (metres)
/// Throws InputError when radius <= 0 (or not finite) or min_neighbours < 1.
FilterResult radius_outlier_removal(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                                    const RadiusOptions& options = {});

/// The per-point mean distance to the k nearest other points (what the statistical filter
/// thresholds), from the fast k-d tree. A point whose squared distances overflow or underflow
/// (distances above 1.3e154 or below 1.5e-154) is searched again on the cloud scaled by a power
/// of two, so that scaling the cloud by one scales the distances by it, bit for bit, wherever
/// both are doubles; inf only where a distance exceeds a double.
/// @param[in] P  #P by 3 positions
/// @return #P mean distances (metres)
Eigen::VectorXd mean_neighbour_distances(const Eigen::Ref<const Eigen::MatrixX3d>& P, int k);

}  // namespace workspan
