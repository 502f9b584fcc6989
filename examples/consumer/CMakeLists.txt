# A program of your own that uses terramap as a library, through its installed CMake package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<terramap install prefix>
#   cmake --build build-consumer && build-consumer/consumer data/scans/samp11-utm.pcd
cmake_minimum_required(VERSION 3.16)
project(terramap_consumer LANGUAGES CXX)

find_package(terramap 0.1 REQUIRED)

add_executable(consumer main.cpp)
# Include folders, definitions, C++17 and PCL / OpenCV / ... come with the targets.
target_link_libraries(consumer PRIVATE terramap::filters terramap::pipeline terramap::io)
# The shipped models of the install (share/terramap/models), the default of the model argument.
target_compile_definitions(consumer PRIVATE TERRAMAP_MODELS_DIR="${terramap_DATA_DIR}/models")
