// Explicit instantiation of ColumnMinFilter for the common PCL point types.
#include "terramap/filters/impl/column_min_filter.hpp"

namespace terramap {

template class ColumnMinFilter<pcl::PointXYZ>;
template class ColumnMinFilter<pcl::PointXYZI>;
template class ColumnMinFilter<pcl::PointXYZL>;
template class ColumnMinFilter<pcl::PointXYZRGB>;
template class ColumnMinFilter<pcl::PointXYZRGBA>;
template class ColumnMinFilter<pcl::PointXYZRGBL>;
template class ColumnMinFilter<pcl::PointXYZINormal>;
template class ColumnMinFilter<pcl::PointNormal>;

}  // namespace terramap
