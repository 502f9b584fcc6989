# lib/viewer: `terramap view`.
#  - terramap_viewer_scene (static, PCL-free): colours, legends, frustums, camera, input reading;
#    linked into the terramap executable and the tests.
#  - terramap_viewer (MODULE, libterramap_viewer.so): src/viewer.cpp, the only file that includes
#    PCL visualization / VTK. `terramap view` loads it with dlopen() (build tree: <exe>/../lib;
#    installed: <prefix>/lib/terramap), so no other command ever loads VTK.
add_library(terramap_viewer_scene src/scene.cpp src/scene_io.cpp)
target_include_directories(terramap_viewer_scene PUBLIC include)
target_link_libraries(terramap_viewer_scene PUBLIC terramap_io terramap_core)

find_package(PCL 1.13 QUIET COMPONENTS common visualization)
find_package(X11 QUIET)
if(PCL_VISUALIZATION_FOUND AND X11_FOUND)
  add_library(terramap_viewer MODULE src/viewer.cpp)
  target_include_directories(terramap_viewer PRIVATE include)
  target_include_directories(terramap_viewer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(terramap_viewer PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(terramap_viewer PRIVATE ${PCL_LIBRARIES} X11::X11)
  set_target_properties(terramap_viewer PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(TERRAMAP_SANITIZE)
    # PCL 1.13's own header code (pcl_visualizer.hpp, compiled into this module) calls
    # vtkPolyDataMapper members on a vtkDataSetMapper when colour handlers are switched: a vptr
    # mismatch inside PCL that UBSan reports and we cannot fix here. Everything else stays checked.
    target_compile_options(terramap_viewer PRIVATE -fno-sanitize=vptr)
  endif()
  if(NOT TERRAMAP_SANITIZE AND NOT TERRAMAP_FUZZ)  # clang leaves sanitizer runtime symbols undefined
    target_link_options(terramap_viewer PRIVATE -Wl,--no-undefined)
  endif()
  install(TARGETS terramap_viewer LIBRARY DESTINATION lib/terramap)
else()
  message(STATUS "PCL visualization or X11 not found: terramap view will report the viewer module missing")
endif()
