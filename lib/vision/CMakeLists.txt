# lib/vision: dense visual features, training pixels from LIDAR labels (Zhou et al. §6).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
file(GLOB TERRAMAP_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terramap_vision ${TERRAMAP_VISION_SOURCES})
target_include_directories(terramap_vision PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(terramap_vision SYSTEM PUBLIC "$<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>")  # opencv_* carry them when installed
target_link_libraries(terramap_vision PUBLIC terramap_geometry terramap_learning ${OpenCV_LIBS})
# Also linked into the camera module of the terramap executable (apps/CMakeLists.txt).
set_target_properties(terramap_vision PROPERTIES POSITION_INDEPENDENT_CODE ON)
