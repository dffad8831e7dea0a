// SPDX-License-Identifier: GPL-3.0-or-later
// The map variants Figures 5 and 6 (experiments fig5_pipeline, fig6_contours) draw side by
// side: the paper's spline, and the recommended preset with each mapping model.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/format.h"
#include "common/output.h"
#include "io/mesh_io.h"
#include "pipeline/pipeline.h"
#include "table.h"

namespace workspan::experiments {

struct Variant {
  MapPreset preset;
  MapModel model;
  std::string name() const { return preset_name(preset) + "_" + map_model_name(model); }
  MapOptions options() const {
    MapOverrides o;
    // Each preset's own model needs no override (a radial override of the paper preset
    // would be refused for its kernel).
    if (model != map_options(preset).model) o.model = model;
    MapOptions m = map_options(preset, o);
    m.allow_folds = true;  // the paper's spline folds; its folds are what is measured
    return m;
  }
};

inline const std::vector<Variant>& figure_variants() {
  static const std::vector<Variant> v = {{MapPreset::Paper, MapModel::Tps},
                                         {MapPreset::Recommended, MapModel::Radial},
                                         {MapPreset::Recommended, MapModel::Flow},
                                         {MapPreset::Recommended, MapModel::Tps}};
  return v;
}

/// A line set at `path` (a PLY edge element) and beside it as tubes (write_line_set), both
/// staged in `tx`.
inline void stage_line_set(OutputTransaction& tx, const std::filesystem::path& path,
                           const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E) {
  write_line_set(tx.stage(path), tx.stage(tubes_path(path)), V, E);
}

}  // namespace workspan::experiments
