# lib/observe: terrain learned by watching (Yi, Song & Cho 2014 sec. 3): moving objects (MOG2),
# tracking and association (Algorithm 1), the human / vehicle classifier (sec. 3.2), path maps
# (Algorithm 2), terrain data with mean-shift background (sec. 3.4) and the observe pipeline.
# PCL-free: OpenCV core, imgproc, video. Linked into the camera module.
find_package(OpenCV REQUIRED COMPONENTS core imgproc video)
file(GLOB TERRAMAP_OBSERVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terramap_observe ${TERRAMAP_OBSERVE_SOURCES})
target_include_directories(terramap_observe PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_observe PUBLIC terramap_vision opencv_video)
set_target_properties(terramap_observe PROPERTIES POSITION_INDEPENDENT_CODE ON)
