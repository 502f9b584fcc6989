add_library(terramap_geometry src/column_grid.cpp src/ground_features.cpp src/tin.cpp src/camera.cpp src/smrf.cpp src/trajectory_metrics.cpp)
terramap_position_independent(terramap_geometry)
target_include_directories(terramap_geometry PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_geometry PUBLIC terramap_core PRIVATE CGAL::CGAL)
