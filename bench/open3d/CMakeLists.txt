# The Open3D peer of `terramap rgbd-map` (issue 10): a separate CMake project, NOT part of the main
# tree. terramap never links Open3D; scripts/bench installs the peer (scripts/setup --bench, Debian
# libopen3d-dev 0.16), configures this folder into build/open3d-bench and runs open3d_rgbd.
cmake_minimum_required(VERSION 3.16)
project(terramap_open3d_bench LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(Open3D REQUIRED)  # its version file accepts only an exact version: checked here instead
if(NOT Open3D_VERSION VERSION_GREATER_EQUAL 0.16 OR NOT Open3D_VERSION VERSION_LESS 0.17)
  message(WARNING "open3d bench: written for Open3D 0.16, found ${Open3D_VERSION}")
endif()
find_package(OpenMP REQUIRED)
add_executable(open3d_rgbd open3d_rgbd.cpp)
target_link_libraries(open3d_rgbd PRIVATE Open3D::Open3D OpenMP::OpenMP_CXX)
target_compile_options(open3d_rgbd PRIVATE -Wall -Wextra)
