find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# OpenCV core + imgproc only (cv::Mat, colour conversion); images are read and written through
# libpng and libjpeg in src/image.cpp, not imgcodecs (see there).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(terramap_io src/io.cpp src/pcl_io.cpp src/mesh.cpp src/calibration.cpp src/image.cpp src/trajectory.cpp)
target_include_directories(terramap_io PUBLIC include)
target_include_directories(terramap_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(terramap_io PUBLIC terramap_core terramap_geometry opencv_core opencv_imgproc
  PRIVATE terramap_pcl yaml-cpp PNG::PNG JPEG::JPEG)
