add_library(terramap_filters src/column_min_filter.cpp src/ground_segmentation.cpp)
target_include_directories(terramap_filters PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_filters PUBLIC terramap_geometry terramap_pipeline terramap_pcl)
