add_library(terramap_registration src/rgbd_icp.cpp)
target_include_directories(terramap_registration PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_registration PUBLIC terramap_mapping terramap_pcl)
