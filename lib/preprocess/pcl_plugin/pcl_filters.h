// SPDX-License-Identifier: GPL-3.0-or-later
// The interface of the PCL filter plugin (pcl_filters.cpp), loaded with dlopen by preprocess/
// the first time a filter runs with the PCL backend. A plain C interface: raw arrays in and
// out, so that no PCL or Eigen type crosses between the program and the plugin.
#pragma once

#include <cstddef>
#include <cstdint>

/// File name of the plugin, looked up beside the program (or module) that runs the filter and
/// then at the path it was built to.
#define WORKSPAN_PCL_FILTERS_PLUGIN_NAME "libworkspan_pcl_filters.so"

/// Which PCL filter, and what `a` and `b` mean for it.
enum WorkspanPclFilter : int {
  kWorkspanPclStatistical = 0,  ///< StatisticalOutlierRemoval: a = mean k, b = std ratio
  kWorkspanPclRadius = 1,       ///< RadiusOutlierRemoval: a = radius, b = min neighbours
  kWorkspanPclUniform = 2,      ///< UniformSampling: a = leaf (radius search), b unused
};

/// Run one PCL filter on `n` points (`xyz`: x, y, z floats per point) and write the indices of
/// the points it keeps, in the order PCL gives them, to `kept` (room for n) and their number to
/// `*kept_count`. 0 on success; -1 when PCL threw, with its message in `message` (NUL-ended,
/// at most `message_size` bytes).
extern "C" int workspan_pcl_filter(int filter, const float* xyz, std::size_t n, double a, double b,
                                   std::int64_t* kept, std::size_t* kept_count, char* message,
                                   std::size_t message_size);
using WorkspanPclFilterFn = int (*)(int, const float*, std::size_t, double, double, std::int64_t*,
                                    std::size_t*, char*, std::size_t);
