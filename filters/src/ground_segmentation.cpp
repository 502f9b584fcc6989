// Explicit instantiation of GroundSegmentation for the common PCL point types.
#include "terramap/filters/impl/ground_segmentation.hpp"

namespace terramap {

template class GroundSegmentation<pcl::PointXYZ>;
template class GroundSegmentation<pcl::PointXYZI>;
template class GroundSegmentation<pcl::PointXYZL>;
template class GroundSegmentation<pcl::PointXYZRGB>;
template class GroundSegmentation<pcl::PointXYZRGBA>;
template class GroundSegmentation<pcl::PointXYZRGBL>;
template class GroundSegmentation<pcl::PointXYZINormal>;
template class GroundSegmentation<pcl::PointNormal>;

}  // namespace terramap
