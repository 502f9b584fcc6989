find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# terramap_io: clouds, meshes, calibrations, trajectories, LAS, atomic outputs. OpenCV-free, so
# that the commands which never touch an image (ground, ground-train, ground-eval, report, run)
# do not load OpenCV and what it pulls in (TBB, BLAS / LAPACK, gfortran, GLX, X11: 18 shared
# libraries and 10-13 ms of every start-up on the 2-core VM of scripts/bench).
add_library(terramap_io src/io.cpp src/output_set.cpp src/cloud_io.cpp src/ply_header.cpp src/mesh.cpp src/calibration.cpp src/trajectory.cpp src/las.cpp src/las_crs.cpp src/laz.cpp src/laz_write.cpp
  src/rgbd_sequence.cpp src/color_cloud.cpp src/camera_sequence.cpp src/yaml.cpp src/video_header.cpp src/model_path.cpp src/params_yaml.cpp src/bag.cpp src/bag_file.cpp src/rosbag.cpp src/mcap.cpp src/ros2bag.cpp src/ros_messages.cpp src/ros_tf.cpp)
target_include_directories(terramap_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
# Bag chunks: ROS 1 (rosbag.cpp) bz2 (libbz2-dev) and lz4 (liblz4-dev, linked by name); MCAP
# (mcap.cpp) zstd (libzstd-dev, by name) and lz4; ROS 2 .db3 storage (ros2bag.cpp) sqlite3.
target_link_libraries(terramap_io PUBLIC terramap_core terramap_geometry PRIVATE yaml-cpp BZip2::BZip2 lz4 zstd SQLite::SQLite3)
# Position-independent, as every library the Python module (python/) links.
terramap_position_independent(terramap_io)

# terramap_image: image files (terramap/io/image.hpp) as cv::Mat. OpenCV core + imgproc only
# (cv::Mat, colour conversion); images are read and written through libpng and libjpeg in
# src/image.cpp, not imgcodecs (see there). Position-independent: it is also linked into the
# camera module of the terramap executable (apps/CMakeLists.txt).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(terramap_image src/image.cpp src/rgbd_frames.cpp src/frame_source.cpp src/bag_frames.cpp)
target_include_directories(terramap_image SYSTEM PUBLIC "$<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>")  # opencv_* carry them when installed
target_link_libraries(terramap_image PUBLIC terramap_io opencv_core opencv_imgproc PRIVATE PNG::PNG JPEG::JPEG)
set_target_properties(terramap_image PROPERTIES POSITION_INDEPENDENT_CODE ON)
