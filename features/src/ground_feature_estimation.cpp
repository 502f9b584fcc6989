// Explicit instantiation of GroundFeatureEstimation for the point types of core/pcl_point_types.hpp.
#include "terramap/features/impl/ground_feature_estimation.hpp"

namespace terramap {

#define TERRAMAP_INSTANTIATE(T) template class GroundFeatureEstimation<T>;
TERRAMAP_PCL_POINT_TYPES(TERRAMAP_INSTANTIATE)
#undef TERRAMAP_INSTANTIATE

}  // namespace terramap
