# libFuzzer harnesses (TERRAMAP_FUZZ=ON; clang only). scripts/fuzz configures, builds and runs
# them. The same fuzz_*.cpp files are replayed without libFuzzer by test_fuzz_regress
# (tests/CMakeLists.txt) in the normal build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TERRAMAP_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()

set(TERRAMAP_FUZZ_COMPILE_FLAGS -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The whole build gets the sanitizer and coverage flags: every compiled target of every
# directory processed so far (this directory is added last by the top CMakeLists.txt).
function(terramap_fuzz_instrument dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      target_compile_options(${t} PRIVATE ${TERRAMAP_FUZZ_COMPILE_FLAGS})
      target_link_options(${t} PRIVATE -fsanitize=address,undefined)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(s IN LISTS subdirs)
    terramap_fuzz_instrument(${s})
  endforeach()
endfunction()
terramap_fuzz_instrument(${CMAKE_SOURCE_DIR})

add_compile_options(${TERRAMAP_FUZZ_COMPILE_FLAGS})

# Harness -> the libraries it needs (only these get built by scripts/fuzz).
set(TERRAMAP_FUZZ_LIBS_bin terramap_io)
set(TERRAMAP_FUZZ_LIBS_label terramap_io)
set(TERRAMAP_FUZZ_LIBS_pcd terramap_io)
set(TERRAMAP_FUZZ_LIBS_ply terramap_io)
set(TERRAMAP_FUZZ_LIBS_calib_yaml terramap_io)
set(TERRAMAP_FUZZ_LIBS_calib_kitti terramap_io)
set(TERRAMAP_FUZZ_LIBS_png terramap_image)
set(TERRAMAP_FUZZ_LIBS_jpeg terramap_image)
set(TERRAMAP_FUZZ_LIBS_tum terramap_io)
set(TERRAMAP_FUZZ_LIBS_ground_model terramap_io terramap_pipeline)
set(TERRAMAP_FUZZ_LIBS_visual_model terramap_io terramap_vision)
set(TERRAMAP_FUZZ_LIBS_mesh terramap_io)
set(TERRAMAP_FUZZ_LIBS_report_json terramap_io terramap_report)
set(TERRAMAP_FUZZ_LIBS_report_csv terramap_io terramap_report)
set(TERRAMAP_FUZZ_LIBS_kitti_poses terramap_viewer_scene)
set(TERRAMAP_FUZZ_LIBS_las terramap_io)
set(TERRAMAP_FUZZ_LIBS_camera_json terramap_io)
set(TERRAMAP_FUZZ_LIBS_redwood_log terramap_io)
set(TERRAMAP_FUZZ_LIBS_rgbd_lists terramap_io)
set(TERRAMAP_FUZZ_LIBS_pipeline_yaml terramap_cli_objects)
set(TERRAMAP_FUZZ_LIBS_video_header terramap_io)
set(TERRAMAP_FUZZ_LIBS_ovo_models terramap_io terramap_observe)

add_custom_target(terramap_fuzzers)
file(GLOB TERRAMAP_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS TERRAMAP_FUZZ_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" short ${name})
  if(NOT DEFINED TERRAMAP_FUZZ_LIBS_${short})
    message(FATAL_ERROR "tests/fuzz/${name}.cpp: add TERRAMAP_FUZZ_LIBS_${short} to tests/fuzz/CMakeLists.txt")
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${TERRAMAP_FUZZ_LIBS_${short}})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(terramap_fuzzers ${name})
endforeach()

# Small seeds from data/ (run by scripts/fuzz).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(fuzz_seedgen seedgen.cpp)
target_link_libraries(fuzz_seedgen PRIVATE terramap_io terramap_image terramap_vision terramap_observe terramap_pcl opencv_imgcodecs)
target_link_options(fuzz_seedgen PRIVATE -fsanitize=address,undefined)
add_dependencies(terramap_fuzzers fuzz_seedgen)
