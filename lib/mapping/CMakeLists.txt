# lib/mapping: RGB-D odometry (Yi, Song & Cho 2014 sec. 4, Algorithm 3) and the semantic voxel map.
# PCL-free: OpenCV (core, imgproc, features2d) and Eigen. Linked into the camera module.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d)
file(GLOB TERRAMAP_MAPPING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terramap_mapping ${TERRAMAP_MAPPING_SOURCES})
target_include_directories(terramap_mapping PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_mapping PUBLIC terramap_geometry opencv_core opencv_imgproc opencv_features2d)
set_target_properties(terramap_mapping PROPERTIES POSITION_INDEPENDENT_CODE ON)
