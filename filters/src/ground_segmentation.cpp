// Explicit instantiation of GroundSegmentation for the point types of core/pcl_point_types.hpp.
#include "terramap/filters/impl/ground_segmentation.hpp"

namespace terramap {

#define TERRAMAP_INSTANTIATE(T) template class GroundSegmentation<T>;
TERRAMAP_PCL_POINT_TYPES(TERRAMAP_INSTANTIATE)
#undef TERRAMAP_INSTANTIATE

}  // namespace terramap
