// Explicit instantiation of ColumnMinFilter for the point types of core/pcl_point_types.hpp.
#include "terramap/filters/impl/column_min_filter.hpp"

namespace terramap {

#define TERRAMAP_INSTANTIATE(T) template class ColumnMinFilter<T>;
TERRAMAP_PCL_POINT_TYPES(TERRAMAP_INSTANTIATE)
#undef TERRAMAP_INSTANTIATE

}  // namespace terramap
