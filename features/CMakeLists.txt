# pcl::Feature's own initCompute (instantiated with the class) names pcl::search::KdTree and
# OrganizedNeighbor: their precompiled instances are in pcl_search and pcl_kdtree.
find_package(PCL 1.13 REQUIRED COMPONENTS search kdtree)
add_library(terramap_features src/ground_feature_estimation.cpp)
target_include_directories(terramap_features PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_features PUBLIC terramap_geometry terramap_pcl pcl_search pcl_kdtree)
