find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# OpenCV core + imgproc only (cv::Mat, colour conversion); images are read and written through
# libpng and libjpeg in src/image.cpp, not imgcodecs (see there).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(terramap_io src/io.cpp src/output_set.cpp src/cloud_io.cpp src/mesh.cpp src/calibration.cpp src/image.cpp src/trajectory.cpp src/las.cpp)
target_include_directories(terramap_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(terramap_io SYSTEM PUBLIC "$<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>")  # opencv_* carry them when installed
target_link_libraries(terramap_io PUBLIC terramap_core terramap_geometry opencv_core opencv_imgproc
  PRIVATE yaml-cpp PNG::PNG JPEG::JPEG)
