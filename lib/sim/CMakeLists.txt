# lib/sim: procedural scenes with exact ground truth (forest traverse).
find_package(OpenCV REQUIRED COMPONENTS core)
add_library(terramap_sim src/forest.cpp src/rgbd.cpp src/street.cpp)
target_include_directories(terramap_sim PUBLIC include)
target_include_directories(terramap_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(terramap_sim PUBLIC terramap_geometry opencv_core)
