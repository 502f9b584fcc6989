add_executable(terramap main.cpp cli.cpp common.cpp vision_common.cpp cmd_ground.cpp cmd_ground_train.cpp
  cmd_ground_eval.cpp cmd_selfsup.cpp cmd_visual_classify.cpp cmd_visual_eval.cpp cmd_simulate.cpp
  cmd_run.cpp batch.cpp cmd_report.cpp cmd_view.cpp)
find_package(yaml-cpp REQUIRED)
target_link_libraries(terramap PRIVATE terramap_pipeline terramap_io terramap_sim yaml-cpp terramap_report)
# terramap view: scene building only; the viewer (VTK) is a module loaded with dlopen().
target_link_libraries(terramap PRIVATE terramap_viewer_scene ${CMAKE_DL_LIBS})
target_compile_definitions(terramap PRIVATE TERRAMAP_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
# The data folder: $TERRAMAP_DATA, else <exe>/../share/terramap when installed (found from
# /proc/self/exe), else the source tree's data/ (a build-tree binary). See dataDir() in cli.cpp.
include(GNUInstallDirs)
file(RELATIVE_PATH TERRAMAP_EXE_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/terramap)
set_property(SOURCE cli.cpp APPEND PROPERTY COMPILE_DEFINITIONS TERRAMAP_EXE_TO_DATA_DIR="${TERRAMAP_EXE_TO_DATA}")
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_DEFINITIONS TERRAMAP_VERSION="${PROJECT_VERSION}")
