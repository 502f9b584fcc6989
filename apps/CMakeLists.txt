# The terramap executable. What a command needs beyond the ground pipeline is a shared module
# loaded with dlopen() when that command runs (module.hpp), so that the one-shot commands
# (ground, ground-train, ground-eval, report, run over ground stages, --version) load no more than
# they use:
#  - libterramap_camera.so (below): the camera commands (camera_module.cpp dispatches them); OpenCV;
#  - libterramap_viewer.so (lib/viewer): view; PCL visualization, VTK.
find_package(yaml-cpp REQUIRED)
# The executable's commands without main(): also linked by the pipeline-file fuzz harness
# (tests/fuzz/fuzz_pipeline_yaml.cpp), which reads pipeline files through `terramap run --dry-run`.
add_library(terramap_cli_objects OBJECT cli.cpp common.cpp module.cpp registry.cpp camera_args.cpp cmd_ground.cpp cmd_ground_train.cpp
  cmd_ground_eval.cpp cmd_run.cpp batch.cpp cmd_report.cpp cmd_view.cpp cmd_traj_eval.cpp cmd_bag_info.cpp)
target_link_libraries(terramap_cli_objects PUBLIC terramap_pipeline terramap_io yaml-cpp terramap_report)
target_include_directories(terramap_cli_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The camera commands' flag tables (camera_args.cpp) read the settings descriptions of the odometry,
# the observer, the object and terrain classifiers: headers without OpenCV (terramap/core only),
# no library (the commands run in the camera module).
target_include_directories(terramap_cli_objects PRIVATE ${CMAKE_SOURCE_DIR}/lib/mapping/include ${CMAKE_SOURCE_DIR}/lib/observe/include
  ${CMAKE_SOURCE_DIR}/lib/vision/include ${CMAKE_SOURCE_DIR}/lib/sim/include)
# terramap view: scene building only; the viewer (VTK) is a module loaded with dlopen().
target_link_libraries(terramap_cli_objects PUBLIC terramap_viewer_scene ${CMAKE_DL_LIBS})
target_compile_definitions(terramap_cli_objects PRIVATE TERRAMAP_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
add_executable(terramap main.cpp)
target_link_libraries(terramap PRIVATE terramap_cli_objects)
# A shared library is only recorded as needed when something of it is used.
target_link_options(terramap PRIVATE "LINKER:--as-needed")
# The data folder: $TERRAMAP_DATA, else <exe>/../share/terramap when installed (found from
# /proc/self/exe), else the source tree's data/ (a build-tree binary). See dataDir() in cli.cpp.
include(GNUInstallDirs)
file(RELATIVE_PATH TERRAMAP_EXE_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/terramap)
set_property(SOURCE cli.cpp APPEND PROPERTY COMPILE_DEFINITIONS TERRAMAP_EXE_TO_DATA_DIR="${TERRAMAP_EXE_TO_DATA}")
set_property(SOURCE main.cpp camera_args.cpp APPEND PROPERTY COMPILE_DEFINITIONS TERRAMAP_VERSION="${PROJECT_VERSION}")

# The camera module: the camera commands and the OpenCV side of terramap (lib/vision, lib/sim,
# terramap_image, terramap_selfsup). It takes everything else (core, io, geometry, learning,
# pipeline, the apps' shared code) from the executable, which exports its symbols and, with
# static libraries, holds those libraries whole: one copy of each in the process.
set(TERRAMAP_HOST_LIBS terramap_core terramap_io terramap_geometry terramap_learning terramap_pipeline)
set(TERRAMAP_CAMERA_LIBS terramap_simfolders terramap_selfsup terramap_rgbd terramap_mapping terramap_observe terramap_vision terramap_sim terramap_image)
set_target_properties(terramap PROPERTIES ENABLE_EXPORTS ON)
# The sources, compiled against the libraries' headers (usage requirements) only: the module's
# link line is given below.
add_library(terramap_camera_objects OBJECT camera_module.cpp cmd_selfsup.cpp cmd_visual_classify.cpp
  cmd_visual_eval.cpp cmd_simulate.cpp vision_common.cpp cmd_terrain.cpp cmd_rgbd_map.cpp
  cmd_object_train.cpp cmd_object_eval.cpp object_crops.cpp cmd_observe.cpp cmd_online.cpp)
target_link_libraries(terramap_camera_objects PRIVATE ${TERRAMAP_CAMERA_LIBS} ${TERRAMAP_HOST_LIBS} opencv_videoio)
# observe --video: FFmpeg's log (libavutil, the one OpenCV's videoio uses) is taken over, so that its
# lines never reach stderr and a damaged frame is reported in one line of terramap's own.
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(AVUTIL IMPORTED_TARGET libavutil)
endif()
if(AVUTIL_FOUND)
  target_link_libraries(terramap_camera_objects PRIVATE PkgConfig::AVUTIL)
  target_compile_definitions(terramap_camera_objects PRIVATE TERRAMAP_HAVE_AVUTIL=1)
  set(_terramap_avutil PkgConfig::AVUTIL)
else()
  message(WARNING "libavutil not found (apt-get install libavutil-dev): observe --video leaves FFmpeg's log on stderr")
  set(_terramap_avutil)
endif()
set_target_properties(terramap_camera_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
set_property(SOURCE camera_module.cpp APPEND PROPERTY COMPILE_DEFINITIONS TERRAMAP_VERSION="${PROJECT_VERSION}")
add_library(terramap_camera MODULE $<TARGET_OBJECTS:terramap_camera_objects>)
get_target_property(_terramap_core_type terramap_core TYPE)
if(_terramap_core_type STREQUAL "STATIC_LIBRARY")
  # The executable: every member of the host libraries (the module uses parts the commands of
  # the executable do not).
  # (One call: link options are de-duplicated.)
  set(_terramap_host_archives)
  foreach(l IN LISTS TERRAMAP_HOST_LIBS)
    list(APPEND _terramap_host_archives "$<TARGET_FILE:${l}>")
  endforeach()
  target_link_options(terramap PRIVATE "LINKER:--whole-archive" ${_terramap_host_archives} "LINKER:--no-whole-archive")
  # The module: the camera-side archives (position-independent) and their outside libraries;
  # the host libraries are left undefined here and found in the executable when it is loaded.
  find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d video videoio)
  find_package(PNG REQUIRED)
  find_package(JPEG REQUIRED)
  set(_terramap_camera_archives)
  foreach(l IN LISTS TERRAMAP_CAMERA_LIBS)
    list(APPEND _terramap_camera_archives "$<TARGET_FILE:${l}>")
  endforeach()
  target_link_libraries(terramap_camera PRIVATE ${_terramap_camera_archives} opencv_videoio opencv_video opencv_features2d opencv_imgproc opencv_core PNG::PNG JPEG::JPEG ${_terramap_avutil})
  add_dependencies(terramap_camera ${TERRAMAP_CAMERA_LIBS})
  # Symbols of the archives stay inside the module.
  target_link_options(terramap_camera PRIVATE "LINKER:--exclude-libs,ALL")
else()
  target_link_libraries(terramap_camera PRIVATE ${TERRAMAP_CAMERA_LIBS} opencv_videoio ${_terramap_avutil})
endif()
# Built with the executable (the camera commands are part of it).
add_dependencies(terramap terramap_camera)
