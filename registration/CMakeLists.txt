# rgbd_registration.hpp (header-only, opt-in) derives from pcl::Registration: its users need
# pcl_registration and the kd-tree of pcl::Registration::getFitnessScore (pcl_search, pcl_kdtree).
# The library itself (rgbd_icp.cpp) includes none of them.
find_package(PCL 1.13 REQUIRED COMPONENTS registration search kdtree)
add_library(terramap_registration src/rgbd_icp.cpp)
target_include_directories(terramap_registration PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_registration PUBLIC terramap_mapping terramap_pcl pcl_registration pcl_search pcl_kdtree)
