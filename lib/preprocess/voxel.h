// SPDX-License-Identifier: GPL-3.0-or-later
// Spatially even down-sampling: one sample per voxel, so that slow, lingering parts of a
// demonstration do not outweigh fast ones.
#pragma once

#include "preprocess/report.h"

namespace workspan {

/// One sample per occupied cubic voxel of edge `leaf`, on the grid aligned to the origin
/// (voxel floor(p / leaf)): the sample nearest the voxel's centre (the earliest on a tie),
/// as PCL's UniformSampling chooses. Keeping real samples, rather than VoxelGrid's centroids,
/// keeps their t and other columns.
struct VoxelOptions {
  double leaf = 0.002;  ///< voxel edge, metres (> 0)
  FilterBackend backend = FilterBackend::Fast;
};

/// @param[in] P  #P by 3 positions (metres)
/// Fast: a hash of 64-bit voxel keys. Pcl: UniformSampling, whose voxel index is an int32:
/// when the bounding box holds more than 2^31 voxels PCL would mix voxels up (VoxelGrid
/// returns its input unfiltered), so the cloud is split first into grid-aligned blocks small
/// enough for PCL (the report's note says how many). Throws InputError when leaf <= 0 or a
/// coordinate / leaf is beyond what a 64-bit (Fast) or 32-bit (Pcl) voxel index holds.
FilterResult voxel_downsample(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                              const VoxelOptions& options = {});

/// Number of voxels of edge `leaf` in the bounding box of P, as a double (it can exceed
/// any integer type); PCL's filters need it below 2^31.
double voxel_count(const Eigen::Ref<const Eigen::MatrixX3d>& P, double leaf);

}  // namespace workspan
