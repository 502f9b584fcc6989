# terramap_pipeline: the LIDAR ground pipeline (ground.hpp). OpenCV-free.
add_library(terramap_pipeline src/ground.cpp src/ground_train.cpp src/selfsup_settings.cpp)
terramap_position_independent(terramap_pipeline)
target_include_directories(terramap_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_pipeline PUBLIC terramap_geometry terramap_learning)
# selfsup_settings.cpp reads lib/vision's header-only, OpenCV-free setting descriptions.
target_include_directories(terramap_pipeline PRIVATE ${CMAKE_SOURCE_DIR}/lib/vision/include)

# terramap_selfsup: LIDAR labels train the camera classifier (selfsup.hpp; OpenCV through
# lib/vision). Position-independent: also linked into the camera module (apps/CMakeLists.txt).
add_library(terramap_selfsup src/selfsup.cpp src/online.cpp)
target_link_libraries(terramap_selfsup PUBLIC terramap_pipeline terramap_vision)
set_target_properties(terramap_selfsup PROPERTIES POSITION_INDEPENDENT_CODE ON)

# terramap_rgbd: the RGB-D semantic mapping pipeline (rgbd_mapper.hpp: odometry, V-disparity
# ground, terrain, voxel map). Position-independent: linked into the camera module.
add_library(terramap_rgbd src/rgbd_mapper.cpp)
target_include_directories(terramap_rgbd PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_rgbd PUBLIC terramap_mapping terramap_vision)
set_target_properties(terramap_rgbd PROPERTIES POSITION_INDEPENDENT_CODE ON)

# terramap_simfolders: the simulated recordings written as folders (`terramap simulate`, the
# Python module's simulate_forest).
add_library(terramap_simfolders src/sim_folders.cpp)
target_link_libraries(terramap_simfolders PUBLIC terramap_pipeline terramap_sim terramap_image terramap_io)
set_target_properties(terramap_simfolders PROPERTIES POSITION_INDEPENDENT_CODE ON)
