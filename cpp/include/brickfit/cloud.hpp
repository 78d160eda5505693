// The point cloud type every stage passes on: PCL's, of xyz points in metres.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace brickfit {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

}  // namespace brickfit
