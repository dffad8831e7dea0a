// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/pcl_filter.h"

#include <string>

#include "common/error.h"
#include "common/plugin.h"

namespace workspan {
namespace {

WorkspanPclFilterFn pcl_filter_fn() {
  static const WorkspanPclFilterFn fn = []() -> WorkspanPclFilterFn {
    std::string errors;
    if (void* f = find_plugin_symbol(WORKSPAN_PCL_FILTERS_PLUGIN_NAME,
                                     WORKSPAN_PCL_FILTERS_PLUGIN_PATH, "workspan_pcl_filter",
                                     reinterpret_cast<const void*>(&pcl_filter_fn), errors))
      return reinterpret_cast<WorkspanPclFilterFn>(f);
    throw InputError("cannot run the PCL filters: the plugin " WORKSPAN_PCL_FILTERS_PLUGIN_NAME
                     " did not load (" +
                     errors + "); rebuild workspan or use the fast backend");
  }();
  return fn;
}

}  // namespace

std::vector<Eigen::Index> run_pcl_filter(int filter, const std::vector<float>& xyz, double a,
                                         double b) {
  const std::size_t n = xyz.size() / 3;
  std::vector<std::int64_t> kept(n);
  std::size_t count = 0;
  char message[512] = {0};
  if (pcl_filter_fn()(filter, xyz.data(), n, a, b, kept.data(), &count, message, sizeof message) !=
      0)
    throw ComputeError(std::string("PCL's filter failed: ") + message);
  return std::vector<Eigen::Index>(kept.begin(), kept.begin() + std::ptrdiff_t(count));
}

std::vector<Eigen::Index> run_pcl_filter(int filter, const Eigen::Ref<const Eigen::MatrixX3d>& P,
                                         double a, double b) {
  std::vector<float> xyz(3 * std::size_t(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      xyz[3 * std::size_t(i) + std::size_t(k)] = static_cast<float>(P(i, k));
  return run_pcl_filter(filter, xyz, a, b);
}

}  // namespace workspan
