# lib/sim: procedural scenes with exact ground truth (forest traverse).
find_package(OpenCV REQUIRED COMPONENTS core)
add_library(terramap_sim src/forest.cpp src/rgbd.cpp src/street.cpp src/sim_settings.cpp)
target_include_directories(terramap_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(terramap_sim SYSTEM PUBLIC "$<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>")  # opencv_* carry them when installed
target_link_libraries(terramap_sim PUBLIC terramap_geometry opencv_core)
# Also linked into the camera module of the terramap executable (apps/CMakeLists.txt).
set_target_properties(terramap_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
