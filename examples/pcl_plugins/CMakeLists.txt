# The PCL plugins of terramap, from a program of your own, through the installed CMake package:
#   cmake -S examples/pcl_plugins -B build-plugins -DCMAKE_PREFIX_PATH=<terramap install prefix>
#   cmake --build build-plugins && build-plugins/pcl_plugins data/scans/samp11-utm.pcd
#   build-plugins/pcl_rgbd_registration data/icl_rgbd5
cmake_minimum_required(VERSION 3.16)
project(terramap_pcl_plugins LANGUAGES CXX)

find_package(terramap 0.1 REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io)

add_executable(pcl_plugins main.cpp)
target_link_libraries(pcl_plugins PRIVATE terramap::filters terramap::features terramap::io ${PCL_LIBRARIES})
target_include_directories(pcl_plugins PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(pcl_plugins PRIVATE TERRAMAP_MODELS_DIR="${terramap_DATA_DIR}/models")

add_executable(pcl_rgbd_registration rgbd_registration.cpp)
target_link_libraries(pcl_rgbd_registration PRIVATE terramap::registration terramap::image)
