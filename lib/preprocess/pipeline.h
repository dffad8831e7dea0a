// SPDX-License-Identifier: GPL-3.0-or-later
// The preprocessing steps chained in a fixed order, as `workspan filter` and `map --filter` run
// them: statistical, then radius outlier removal (on the full-rate recording, where an
// inlier has many close neighbours), then voxel down-sampling (even in space), then temporal
// down-sampling to m samples (eq. 8, on what is left).
#pragma once

#include <optional>
#include <string>

#include "preprocess/outliers.h"
#include "preprocess/report.h"
#include "preprocess/temporal.h"
#include "preprocess/voxel.h"

namespace workspan {

struct FilterPipeline {
  std::optional<StatisticalOptions> statistical;
  std::optional<RadiusOptions> radius;
  std::optional<VoxelOptions> voxel;
  std::optional<Eigen::Index> downsample;  ///< m, the samples to keep (eq. 8)

  bool empty() const { return !statistical && !radius && !voxel && !downsample; }
};

struct PipelineResult {
  std::vector<Eigen::Index> kept;     ///< rows of the input kept by every step, ascending
  std::vector<FilterReport> reports;  ///< one per step run, in order
};

/// Run the steps that are set, in the order above.
/// @param[in] P  #P by 3 positions (metres)
PipelineResult run_filters(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                           const FilterPipeline& pipeline);

/// Throws InputError naming the step and the value at fault (in the spec's words: K, STD,
/// RADIUS, MIN, LEAF, M) when a step that is set cannot run: K < 1, RADIUS not > 0, MIN < 1,
/// LEAF not > 0, M < 1.
void check_filters(const FilterPipeline& pipeline);

/// Parse a filter spec, steps separated by ';' in any order (they run in the order above):
/// "sor", "sor=K,STD", "ror", "ror=RADIUS,MIN", "voxel", "voxel=LEAF", "downsample=M";
/// a step without values uses its defaults; "none" or "" is no step. Throws InputError
/// naming the step and the value at fault.
FilterPipeline parse_filter_spec(const std::string& spec);

/// The spec of the steps that are set, in the order they run, every value written out
/// (shortest decimals that read back exactly), or "none": parse_filter_spec reads it back to
/// the same steps (the backends apart, which a spec does not name). E.g. "ror=0.005,2".
std::string filter_spec(const FilterPipeline& pipeline);

}  // namespace workspan
