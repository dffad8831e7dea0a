// SPDX-License-Identifier: GPL-3.0-or-later
// The one call into PCL's io library (pcl::PCDReader), built as a plugin that io/points.cpp
// loads with dlopen the first time a .pcd file is read. PCL's io library brings about 60
// shared libraries (VTK, OpenNI, Boost), all bound at load time (PCL is linked with -z now):
// linked into the program, they cost every run of the command line CPU time before main, PCD
// or not (bench/README.md, "Command line", has the measurements).
#include <exception>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include "io/pcl_plugin/pcd_reader.h"

extern "C" int workspan_pcd_read(const std::string& path, pcl::PCLPointCloud2& cloud,
                                 std::string& message) {
  try {
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    return pcl::PCDReader().read(path, cloud, origin, orientation, version);
  } catch (const std::exception& e) {
    message = e.what();
    return -1;
  }
}
