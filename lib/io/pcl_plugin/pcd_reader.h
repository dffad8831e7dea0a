// SPDX-License-Identifier: GPL-3.0-or-later
// The interface of the PCD reader plugin (pcd_reader.cpp), loaded with dlopen by io/points.cpp.
#pragma once

#include <string>

namespace pcl {
struct PCLPointCloud2;
}

/// File name of the plugin, looked up beside the program (or module) that reads the file and
/// then at the path it was built to.
#define WORKSPAN_PCD_PLUGIN_NAME "libworkspan_pcd_reader.so"

/// pcl::PCDReader().read(path, cloud, ...): its status (negative on failure, when PCL prints
/// its reason on stderr); an exception from PCL gives -1 with its what() in `message`.
extern "C" int workspan_pcd_read(const std::string& path, pcl::PCLPointCloud2& cloud,
                                 std::string& message);
using WorkspanPcdRead = int (*)(const std::string&, pcl::PCLPointCloud2&, std::string&);
