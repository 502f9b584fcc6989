find_package(yaml-cpp REQUIRED)
add_library(terramap_io src/io.cpp src/pcl_io.cpp src/mesh.cpp src/calibration.cpp)
target_include_directories(terramap_io PUBLIC include)
target_link_libraries(terramap_io PUBLIC terramap_core terramap_geometry PRIVATE terramap_pcl yaml-cpp)
