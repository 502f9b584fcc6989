find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_ground bench_ground.cpp)
  target_link_libraries(bench_ground PRIVATE terramap_pipeline terramap_io benchmark::benchmark)
  target_compile_definitions(bench_ground PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_executable(bench_visual bench_visual.cpp)
  target_link_libraries(bench_visual PRIVATE terramap_selfsup terramap_io terramap_image benchmark::benchmark)
  target_compile_definitions(bench_visual PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Dense terrain classification of a 768x576 frame (Yi, Song & Cho 2014; issue 9: <= 50 ms).
  add_executable(bench_terrain bench_terrain.cpp)
  target_link_libraries(bench_terrain PRIVATE terramap_vision terramap_sim benchmark::benchmark)
  add_executable(bench_scaling bench_scaling.cpp)
  target_link_libraries(bench_scaling PRIVATE terramap_pipeline terramap_io benchmark::benchmark)
  target_compile_definitions(bench_scaling PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The PCL plugins read the cloud in place (issue 23): 10 M points, view against copy.
  add_executable(bench_plugins bench_plugins.cpp)
  target_link_libraries(bench_plugins PRIVATE terramap_filters terramap_features benchmark::benchmark)
  # RGB-D odometry step() on ICL-NUIM living room 1 (issue 10).
  add_executable(bench_rgbd bench_rgbd.cpp)
  target_link_libraries(bench_rgbd PRIVATE terramap_mapping terramap_image benchmark::benchmark)
  target_compile_definitions(bench_rgbd PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Online learning along a simulated forest traverse (issue 8: step <= 30 ms, retraining <= 1 s).
  add_executable(bench_online bench_online.cpp)
  target_link_libraries(bench_online PRIVATE terramap_selfsup terramap_sim terramap_io terramap_image benchmark::benchmark)
  target_compile_definitions(bench_online PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Moving-object detection + tracking on PETS 2009 vtest.avi (issue 9: >= 100 frames/s).
  find_package(OpenCV REQUIRED COMPONENTS core videoio)
  add_executable(bench_observe bench_observe.cpp)
  target_link_libraries(bench_observe PRIVATE terramap_observe opencv_videoio benchmark::benchmark)
  target_compile_definitions(bench_observe PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
# Bag reading speed and peak memory (issue 25): scripts/bench on the 1 GB fixture bags.
add_executable(bench_bag bench_bag.cpp)
target_link_libraries(bench_bag PRIVATE terramap_io)
# Leave-one-out choice of the airborne setting (issue 11): scripts/airborne-loo runs it.
add_executable(airborne_loo airborne_loo.cpp)
find_package(Threads REQUIRED)
target_link_libraries(airborne_loo PRIVATE terramap_pipeline terramap_io Threads::Threads)
target_compile_definitions(airborne_loo PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The one-shot process figures of scripts/bench (start-up, one whole terramap run): medians of
# wall time, CPU time and peak RSS over fresh processes. No Google Benchmark needed.
add_executable(bench_startup startup.cpp)
# Issue 9 result tools (scripts/observe_eval): terramap_plot draws CSV columns as a line plot PNG
# (Fig. 8), terramap_mask_eval rasterises a hand-drawn polygon truth mask and scores a terrain map
# against it (the PETS 2009 paved-vs-not check). OpenCV core/imgproc/imgcodecs only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(terramap_plot plot_png.cpp)
add_executable(terramap_mask_eval mask_eval.cpp)
foreach(_t terramap_plot terramap_mask_eval)
  target_link_libraries(${_t} PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
  target_include_directories(${_t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()
# The drawing itself is terramap::drawLinePlot (lib/vision line_plot.hpp), shared with `terramap online`.
target_link_libraries(terramap_plot PRIVATE terramap_vision)
# Large airborne tiles (issue 26): the ISPRS samples copied into a 1 M / 20 M point LAS, and a
# LAS cut into G x G tiles; scripts/bench times terramap ground on them.
add_executable(make_tiles make_tiles.cpp)
target_link_libraries(make_tiles PRIVATE terramap_io)
target_compile_definitions(make_tiles PRIVATE TERRAMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# LAZ decoding speed (issue 26: >= 5 M points/s on one thread).
add_executable(bench_laz bench_laz.cpp)
target_link_libraries(bench_laz PRIVATE terramap_io)
