// SPDX-License-Identifier: GPL-3.0-or-later
// The calls into PCL's filters (the `pcl` backend of preprocess/), built as a plugin that
// preprocess/ loads with dlopen the first time a filter runs with that backend. PCL's filters,
// search, k-d tree, octree and sample-consensus libraries are bound at load time (PCL is linked
// with -z now): linked into the program they cost every run of the command line tens of
// milliseconds of CPU before main, whether a PCL filter runs or not.
#include "preprocess/pcl_plugin/pcl_filters.h"

#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr cloud_of(const float* xyz, std::size_t n) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i)
    (*cloud)[i] = pcl::PointXYZ(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  cloud->width = static_cast<std::uint32_t>(n);
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

}  // namespace

extern "C" int workspan_pcl_filter(int filter, const float* xyz, std::size_t n, double a, double b,
                                   std::int64_t* kept, std::size_t* kept_count, char* message,
                                   std::size_t message_size) {
  try {
    *kept_count = 0;
    const auto cloud = cloud_of(xyz, n);
    pcl::Indices indices;
    if (filter == kWorkspanPclStatistical) {
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
      sor.setInputCloud(cloud);
      sor.setMeanK(static_cast<int>(a));
      sor.setStddevMulThresh(b);
      sor.filter(indices);
    } else if (filter == kWorkspanPclRadius) {
      pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
      ror.setInputCloud(cloud);
      ror.setRadiusSearch(a);
      ror.setMinNeighborsInRadius(static_cast<int>(b));
      ror.filter(indices);
    } else if (filter == kWorkspanPclUniform) {
      pcl::UniformSampling<pcl::PointXYZ> sampling(true);  // true: record the removed indices
      sampling.setInputCloud(cloud);
      sampling.setRadiusSearch(a);
      pcl::PointCloud<pcl::PointXYZ> out;
      sampling.filter(out);
      std::vector<char> removed(n, 0);
      for (const auto r : *sampling.getRemovedIndices()) removed[static_cast<std::size_t>(r)] = 1;
      for (std::size_t j = 0; j < n; ++j)
        if (!removed[j]) indices.push_back(static_cast<pcl::index_t>(j));
    } else {
      std::snprintf(message, message_size, "unknown PCL filter %d", filter);
      return -1;
    }
    for (const auto i : indices) kept[(*kept_count)++] = static_cast<std::int64_t>(i);
    return 0;
  } catch (const std::exception& e) {
    std::snprintf(message, message_size, "%s", e.what());
    return -1;
  }
}
