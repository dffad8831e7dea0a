// SPDX-License-Identifier: GPL-3.0-or-later
// The `pcl` backend's calls into PCL, through the plugin (pcl_plugin/pcl_filters.h) loaded on
// first use.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "preprocess/pcl_plugin/pcl_filters.h"

namespace workspan {

/// PCL filter `filter` (WorkspanPclFilter, with its `a` and `b`) on #n points given as x, y, z
/// floats: the indices of the points it keeps, in PCL's order. Throws InputError when the
/// plugin does not load, ComputeError when PCL throws.
std::vector<Eigen::Index> run_pcl_filter(int filter, const std::vector<float>& xyz, double a,
                                         double b);
/// The same on #P by 3 positions, rounded to float as PCL's PointXYZ holds them.
std::vector<Eigen::Index> run_pcl_filter(int filter, const Eigen::Ref<const Eigen::MatrixX3d>& P,
                                         double a, double b);

}  // namespace workspan
