find_package(GTest REQUIRED)
include(GoogleTest)

# Tests read the shared real data from ../shared/data beside the checkout when it is present.
get_filename_component(TERRAMAP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

function(terramap_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main terramap_testing)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_library(terramap_testing INTERFACE)
target_include_directories(terramap_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(terramap_testing INTERFACE
  TERRAMAP_SHARED_DATA="${TERRAMAP_SHARED_DATA}"
  TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TERRAMAP_BINARY_DIR="${CMAKE_BINARY_DIR}")

terramap_test(test_io io/test_io.cpp io/test_cloud_reader.cpp io/test_image.cpp io/test_trajectory.cpp io/test_las.cpp io/test_las_crs.cpp io/test_laz.cpp
  io/test_video_header.cpp io/test_rosbag.cpp io/test_ros2bag.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# PCL only to compare the reader with pcl::PCDReader / PLYReader (io/test_cloud_reader.cpp).
# bz2, lz4, zstd and sqlite3 write the bags test_rosbag.cpp and test_ros2bag.cpp read.
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
target_link_libraries(test_io PRIVATE terramap_io terramap_image opencv_imgcodecs opencv_videoio terramap_pcl BZip2::BZip2 lz4 zstd SQLite::SQLite3)

terramap_test(test_core core/test_settings.cpp core/test_key_value.cpp)
target_link_libraries(test_core PRIVATE terramap_core)

terramap_test(test_geometry geometry/test_column_grid.cpp geometry/test_ground_features.cpp geometry/test_tin.cpp geometry/test_smrf.cpp)
target_link_libraries(test_geometry PRIVATE terramap_geometry terramap_filters terramap_features)

terramap_test(test_learning learning/test_svm.cpp learning/test_metrics.cpp learning/test_fuzzy_svm.cpp)
target_link_libraries(test_learning PRIVATE terramap_learning)

# The PCL plugins (filters/): ColumnMinFilter of every point type without a copy, GroundSegmentation.
terramap_test(test_pcl_plugins geometry/test_pcl_plugins.cpp)
target_link_libraries(test_pcl_plugins PRIVATE terramap_filters terramap_io)

terramap_test(test_pipeline pipeline/test_ground.cpp pipeline/test_ground_smrf.cpp)
target_link_libraries(test_pipeline PRIVATE terramap_pipeline terramap_io)

# Runs the terramap executable as a user would (bad input, exit codes, no partial outputs).
terramap_test(test_cli apps/test_cli.cpp)
target_link_libraries(test_cli PRIVATE terramap_io terramap_image terramap_pipeline terramap_selfsup yaml-cpp)
target_compile_definitions(test_cli PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli terramap)
# Bags (issue 25): the fixtures of scripts/bag-fixtures (BUILD/bag-fixtures, written by scripts/test)
# through ground, online, rgbd-map and observe against the folders they came from; bad bags.
terramap_test(test_cli_bags apps/test_cli_bags.cpp)
target_compile_definitions(test_cli_bags PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_bags terramap terramap_camera)
# The data folder of an installed / build-tree executable, --version, a missing TERRAMAP_DATA.
terramap_test(test_cli_install apps/test_cli_install.cpp)
target_compile_definitions(test_cli_install PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_install terramap)
# terramap ground on LAS files: byte-for-byte copies with only the classification set, bad LAS input.
terramap_test(test_cli_las apps/test_cli_las.cpp)
target_link_libraries(test_cli_las PRIVATE terramap_io)
target_compile_definitions(test_cli_las PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_las terramap)

# The lean load path: no OpenCV for --version / ground / run over ground stages; the camera module
# (dlopen) from the build tree and an installed layout; a missing or bad module.
terramap_test(test_cli_modules apps/test_cli_modules.cpp)
target_compile_definitions(test_cli_modules PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>"
  TERRAMAP_CAMERA_MODULE_FILE="$<TARGET_FILE:terramap_camera>")
add_dependencies(test_cli_modules terramap terramap_camera)

terramap_test(test_camera geometry/test_camera.cpp io/test_calibration.cpp)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
target_link_libraries(test_camera PRIVATE terramap_io terramap_geometry ${OpenCV_LIBS})
target_include_directories(test_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# lib/vision tests: one executable per file present.
foreach(vt visual_features training_set scan_labels visual_classifier self_eval kitti_ground_masks line_plot)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vision/test_${vt}.cpp)
    terramap_test(test_${vt} vision/test_${vt}.cpp)
    find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
    target_link_libraries(test_${vt} PRIVATE terramap_vision terramap_io terramap_image terramap_selfsup ${OpenCV_LIBS})
  endif()
endforeach()

# The settings tables of the parts (geometry, learning, vision, mapping) and of their holders.
terramap_test(test_part_settings pipeline/test_part_settings.cpp)
target_link_libraries(test_part_settings PRIVATE terramap_selfsup terramap_mapping)

terramap_test(test_online pipeline/test_online.cpp)
target_link_libraries(test_online PRIVATE terramap_selfsup terramap_sim terramap_io)

terramap_test(test_sim sim/test_forest.cpp sim/test_forest_undergrowth.cpp)
target_link_libraries(test_sim PRIVATE terramap_sim terramap_io terramap_image)

# io::OutputSet / AtomicFile (all-or-nothing outputs) and the strict number parser.
terramap_test(test_output_set io/test_output_set.cpp)
target_link_libraries(test_output_set PRIVATE terramap_io)

# The libFuzzer harnesses of tests/fuzz without libFuzzer: replays tests/fuzz/seeds and
# tests/fuzz/regress (scripts/fuzz builds the fuzzing binaries with clang). Each harness's
# LLVMFuzzerTestOneInput is renamed terramap_fuzz_<name> so that they link together.
file(GLOB TERRAMAP_FUZZ_HARNESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
terramap_test(test_fuzz_regress fuzz/regress_main.cpp ${TERRAMAP_FUZZ_HARNESS_SOURCES})
foreach(src IN LISTS TERRAMAP_FUZZ_HARNESS_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "terramap_fuzz_" entry ${name})
  set_source_files_properties(${src} PROPERTIES COMPILE_DEFINITIONS "LLVMFuzzerTestOneInput=${entry}")
endforeach()
target_link_libraries(test_fuzz_regress PRIVATE terramap_io terramap_image terramap_pipeline terramap_vision terramap_observe terramap_report
                      terramap_viewer_scene terramap_cli_objects)

# terramap report: JSON / CSV parsers, HTML escaping, AUC, SVG plots, the page, the command, and
# the page in headless chromium (skipped when chromium is absent).
terramap_test(test_report report/test_report.cpp)
target_link_libraries(test_report PRIVATE terramap_report terramap_io terramap_image)
target_compile_definitions(test_report PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_report terramap)

# terramap view: the PCL-free scene code, the PLY mesh reader, and the command (screenshots
# rendered off screen under xvfb-run; skipped when xvfb-run is missing).
terramap_test(test_view viewer/test_view.cpp)
target_link_libraries(test_view PRIVATE terramap_viewer_scene terramap_io terramap_image)
target_compile_definitions(test_view PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_view terramap)
if(TARGET terramap_viewer)
  add_dependencies(test_view terramap_viewer)
endif()


# Issue 10 part 1: RGB-D sequence readers, Redwood .log trajectories, trajectory metrics, traj-eval.
terramap_test(test_rgbd_io io/test_rgbd_sequence.cpp)
target_link_libraries(test_rgbd_io PRIVATE terramap_io terramap_image)

# The frame source every camera command reads through (io/frame_source.hpp).
terramap_test(test_frame_source io/test_frame_source.cpp)
target_link_libraries(test_frame_source PRIVATE terramap_image)

terramap_test(test_trajectory_metrics geometry/test_trajectory_metrics.cpp)
target_link_libraries(test_trajectory_metrics PRIVATE terramap_geometry terramap_io)

terramap_test(test_cli_traj_eval apps/test_cli_traj_eval.cpp)
target_link_libraries(test_cli_traj_eval PRIVATE terramap_io)
target_compile_definitions(test_cli_traj_eval PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_traj_eval terramap)

# RGB-D odometry (lib/mapping, Algorithm 3) and its pcl::Registration-style wrapper (registration/).
terramap_test(test_rgbd_odometry mapping/test_rgbd_odometry.cpp)
target_link_libraries(test_rgbd_odometry PRIVATE terramap_mapping terramap_image)
terramap_test(test_rgbd_icp registration/test_rgbd_icp.cpp registration/test_rgbd_registration.cpp)
target_link_libraries(test_rgbd_icp PRIVATE terramap_registration)

# Issue 10 parts 3-4: V-disparity ground plane + MaxWins, the semantic voxel map, its picture,
# and the coloured labelled cloud writer.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
terramap_test(test_vdisparity vision/test_vdisparity.cpp)
target_link_libraries(test_vdisparity PRIVATE terramap_vision terramap_sim terramap_io terramap_image)
terramap_test(test_rgbd_mapper pipeline/test_rgbd_mapper.cpp)
target_link_libraries(test_rgbd_mapper PRIVATE terramap_rgbd terramap_image)
terramap_test(test_semantic_map mapping/test_semantic_map.cpp)
target_link_libraries(test_semantic_map PRIVATE terramap_mapping terramap_io terramap_image)
terramap_test(test_color_cloud io/test_color_cloud.cpp)
target_link_libraries(test_color_cloud PRIVATE terramap_io terramap_pcl)

# terramap rgbd-map as a user runs it (the lead's part of issue 10).
terramap_test(test_cli_rgbd_map apps/test_cli_rgbd_map.cpp)
target_link_libraries(test_cli_rgbd_map PRIVATE terramap_io terramap_image)
target_compile_definitions(test_cli_rgbd_map PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_rgbd_map terramap)

# The terrain classifier (Yi, Song & Cho 2014 §3.4 - 3.5) and its commands terrain-train /
# terrain-eval (issue 9 parts 6 - 7).
terramap_test(test_terrain_classifier vision/test_terrain_classifier.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(test_terrain_classifier PRIVATE terramap_vision ${OpenCV_LIBS})

terramap_test(test_cli_terrain apps/test_cli_terrain.cpp)
target_link_libraries(test_cli_terrain PRIVATE terramap_io terramap_image)
target_compile_definitions(test_cli_terrain PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_terrain terramap)

# Issue 9: the observe pipeline (lib/observe/observer.hpp) on a synthetic street.
terramap_test(test_observer observe/test_observer.cpp)
target_link_libraries(test_observer PRIVATE terramap_observe)

# Issue 9: terramap observe end to end on PETS 2009 and its bad input (a video written here).
terramap_test(test_cli_observe apps/test_cli_observe.cpp)
target_link_libraries(test_cli_observe PRIVATE terramap_io terramap_image opencv_videoio opencv_imgproc)
target_compile_definitions(test_cli_observe PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_observe terramap)

# Issue 8 part 4: the camera + LIDAR sequence folders of terramap online (io::openCameraSequence).
terramap_test(test_camera_sequence io/test_camera_sequence.cpp)
target_link_libraries(test_camera_sequence PRIVATE terramap_io)

# Issue 8 part 4: terramap online on simulated forest sequences (a 6-frame traverse end to end,
# --fixed) and its bad input (missing image, sizes, calibration, scan; empty folder).
terramap_test(test_cli_online apps/test_cli_online.cpp)
target_link_libraries(test_cli_online PRIVATE terramap_io terramap_image yaml-cpp)
target_compile_definitions(test_cli_online PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_online terramap)

# Issue 21 part 5: terramap simulate forest --undergrowth (an unknown value refused cleanly, none =
# the default scene byte for byte, dense recorded with its classes).
terramap_test(test_cli_simulate apps/test_cli_simulate.cpp)
target_link_libraries(test_cli_simulate PRIVATE terramap_io terramap_image)
target_compile_definitions(test_cli_simulate PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_simulate terramap)

# The command registry (apps/command_list.hpp) and what is expanded from it.
terramap_test(test_registry apps/test_registry.cpp)
target_link_libraries(test_registry PRIVATE terramap_cli_objects)
target_compile_definitions(test_registry PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_registry terramap terramap_camera)

# Issue 22 (second hostile-input probe): one file a group of findings, each test reproducing one
# finding. Every test runs the executable TERRAMAP_TEST_EXE names when set (cli_util.hpp
# terramapExe()), so the same tests can be run against an earlier build.
foreach(hg outputs runs observe rgbd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/test_cli_hostile_${hg}.cpp)
    terramap_test(test_cli_hostile_${hg} apps/test_cli_hostile_${hg}.cpp)
    target_link_libraries(test_cli_hostile_${hg} PRIVATE terramap_io terramap_image opencv_videoio opencv_imgproc opencv_imgcodecs)
    target_compile_definitions(test_cli_hostile_${hg} PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
    add_dependencies(test_cli_hostile_${hg} terramap terramap_camera)
  endif()
endforeach()

# Issue 10: Open3D is a benchmark dependency only (bench/open3d, its own CMake project run by
# scripts/bench). Neither the terramap executable nor the camera module it dlopen()s may load it,
# directly or through another library.
add_test(NAME no_open3d_in_terramap
  COMMAND sh -c "out=$(ldd \"$1\" \"$2\") || exit 1; if echo \"$out\" | grep -i open3d; then exit 1; fi"
          sh $<TARGET_FILE:terramap> $<TARGET_FILE:terramap_camera>)
# lib/observe moving objects (Yi, Song & Cho 2014 §3.1, §3.3): MOG2 detection on synthetic frames and
# the PETS 2009 video (cv::VideoCapture, skipped without the shared data), Algorithm 1 tracking and
# Algorithm 2 path maps.
terramap_test(test_observe_motion observe/test_motion.cpp observe/test_tracker.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
target_link_libraries(test_observe_motion PRIVATE terramap_observe opencv_videoio)

# Issue 9 part 3 (Yi, Song & Cho 2014 §3.2): the human / vehicle object classifier (eq. 3 edge
# histograms, one-against-one RBF SVM, grouped cross-validation, model file) and its command
# `terramap object-train` (bad input; a small run on the shared crops, skipped without them).
terramap_test(test_object_classifier observe/test_object_classifier.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(test_object_classifier PRIVATE terramap_observe terramap_io terramap_image)
terramap_test(test_cli_object_train observe/test_cli_object_train.cpp)
target_link_libraries(test_cli_object_train PRIVATE terramap_io terramap_image)
target_compile_definitions(test_cli_object_train PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_object_train terramap terramap_camera)

# Issue 9 part 5 (Yi, Song & Cho 2014 §3.4): mean shift (lib/learning) and the terrain data with
# mean-shift background selection (lib/observe), incl. a simulated street checked against its truth.
terramap_test(test_mean_shift learning/test_mean_shift.cpp)
target_link_libraries(test_mean_shift PRIVATE terramap_learning)

terramap_test(test_terrain_data observe/test_terrain_data.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(test_terrain_data PRIVATE terramap_observe terramap_vision terramap_sim ${OpenCV_LIBS})

# Street simulator (issue 9 part 8): human-like pedestrians, truth boxes, shadows, determinism.
terramap_test(test_street_sim sim/test_street.cpp)
target_link_libraries(test_street_sim PRIVATE terramap_sim)

# Issue 9 result tools of bench/ (terramap_plot, terramap_mask_eval): defined only when the bench
# folder is built (TERRAMAP_BUILD_BENCH, added after tests/; the generator expressions resolve at
# generate time). Shell tests in a scratch folder of the build tree.
if(TERRAMAP_BUILD_BENCH)
  set(_plot_dir ${CMAKE_CURRENT_BINARY_DIR}/plot_tools)
  file(MAKE_DIRECTORY ${_plot_dir})
  # A PNG of the requested size appears: signature, then IHDR width 321 and height 203 (big endian).
  add_test(NAME plot_png_size
    COMMAND sh -c "set -e; rm -f p.png; printf 'n,a,sd_a,b\\n25,0.9,0.02,0.8\\n50,0.92,0.01,\\n100,0.95,0.01,0.85\\n' > p.csv
      \"$1\" p.csv --x n --y a,b --yerr sd_a, --logx --title t --output p.png --size 321x203
      test \"$(od -An -tu1 -N8 p.png | tr -s ' ')\" = ' 137 80 78 71 13 10 26 10'
      test \"$(od -An -tu1 -j16 -N8 p.png | tr -s ' ')\" = ' 0 0 1 65 0 0 0 203'"
      sh $<TARGET_FILE:terramap_plot>
    WORKING_DIRECTORY ${_plot_dir})
  # A missing column: exit 1, one line naming the file and the column, no PNG.
  add_test(NAME plot_bad_column
    COMMAND sh -c "rm -f q.png; printf 'n,a\\n1,2\\n' > q.csv; err=$(\"$1\" q.csv --x n --y zz --output q.png 2>&1)
      test $? -eq 1 && test \"$err\" = \"terramap_plot: q.csv: no column 'zz'\" && test ! -e q.png"
      sh $<TARGET_FILE:terramap_plot>
    WORKING_DIRECTORY ${_plot_dir})
  # Rasterise two polygon files (a 10x10 truth square, a 10x20 road prediction) into 40x30 masks and
  # compare: binary paved error 100/1200, precision 0.5, recall 1; exact labels differ on all 200.
  add_test(NAME mask_eval_draw_compare
    COMMAND sh -c "set -e; printf '# truth\\n1 sq 0,0 9,0 9,9 0,9\\n' > t.txt; printf '2 road 0,0 9,0 9,19 0,19\\n0 hole 20,20 25,20 25,25\\n' > p.txt
      \"$1\" draw t.txt t.png --size 40x30; \"$1\" draw p.txt p.png --size 40x30
      test \"$(\"$1\" compare p.png t.png --paved)\" = 'pixels 1200 error_rate 0.0833 precision 0.5000 recall 1.0000 iou 0.5000'
      test \"$(\"$1\" compare p.png t.png)\" = 'pixels 1200 error_rate 0.1667 precision 0.5000 recall 1.0000 iou 0.5000'
      test \"$(\"$1\" compare t.png t.png --paved)\" = 'pixels 1200 error_rate 0.0000 precision 1.0000 recall 1.0000 iou 1.0000'"
      sh $<TARGET_FILE:terramap_mask_eval>
    WORKING_DIRECTORY ${_plot_dir})
  # A vertex outside the image: exit 1, the file and line named, no PNG.
  add_test(NAME mask_eval_bad_vertex
    COMMAND sh -c "rm -f b.png; printf '1 x 0,0 50,0 0,9\\n' > b.txt; err=$(\"$1\" draw b.txt b.png --size 40x30 2>&1)
      test $? -eq 1 && test \"$err\" = 'terramap_mask_eval: b.txt: line 1: vertex 50,0 outside the 40x30 image' && test ! -e b.png"
      sh $<TARGET_FILE:terramap_mask_eval>
    WORKING_DIRECTORY ${_plot_dir})
  set_tests_properties(plot_png_size plot_bad_column mask_eval_draw_compare mask_eval_bad_vertex PROPERTIES TIMEOUT 60)
endif()
# Airborne LAS tiles (issue 26): units from the CRS, --units, tiles with --buffer against one run
# over the merged cloud.
terramap_test(test_cli_tiles apps/test_cli_tiles.cpp)
target_link_libraries(test_cli_tiles PRIVATE terramap_io)
target_compile_definitions(test_cli_tiles PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_tiles terramap)
# terramap ground on LAZ (issue 26) against the same points as LAS, decoded by laz-perf
# (scripts/laz-fixtures into the build folder; skipped without it).
terramap_test(test_cli_laz apps/test_cli_laz.cpp)
target_link_libraries(test_cli_laz PRIVATE terramap_io)
target_compile_definitions(test_cli_laz PRIVATE TERRAMAP_EXE="$<TARGET_FILE:terramap>")
add_dependencies(test_cli_laz terramap)
