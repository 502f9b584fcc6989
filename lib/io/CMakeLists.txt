add_library(terramap_io src/io.cpp src/pcl_io.cpp src/mesh.cpp)
target_include_directories(terramap_io PUBLIC include)
target_link_libraries(terramap_io PUBLIC terramap_core PRIVATE terramap_pcl)
