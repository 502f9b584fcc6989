# Install rules, the CMake package (find_package(terramap)) and the Debian package (CPack).
# Included at the end of the top CMakeLists.txt, after every target is defined.
#
#   cmake --install BUILD --prefix P   P/bin/terramap, P/lib/libterramap_*.a (.so with
#                                      BUILD_SHARED_LIBS=ON), P/include/terramap/<module>/,
#                                      P/lib/cmake/terramap/, P/share/terramap/{models,calib,...}
#   cpack -G DEB (scripts/package)     terramap_<v>_<arch>.deb (executable + data) and
#                                      terramap-dev_<v>_<arch>.deb (libraries, headers, package)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TERRAMAP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/terramap CACHE STRING
    "Where terramapConfig.cmake is installed (relative to the prefix)")
mark_as_advanced(TERRAMAP_INSTALL_CMAKEDIR)

# module target -> exported name terramap::<module>
# image: image files (terramap/io/image.hpp, OpenCV); observe: terrain learned by watching (OpenCV video); mapping: RGB-D odometry and the voxel map (OpenCV); selfsup: terramap/pipeline/selfsup.hpp (OpenCV);
# rgbd: terramap/pipeline/rgbd_mapper.hpp (OpenCV); io and pipeline are OpenCV-free.
set(TERRAMAP_MODULES core io image geometry learning vision observe mapping pipeline selfsup rgbd sim filters features registration)
set(TERRAMAP_MODULE_TARGETS)
foreach(m IN LISTS TERRAMAP_MODULES)
  set(t terramap_${m})
  if(NOT TARGET ${t})
    message(FATAL_ERROR "terramapInstall.cmake: no target ${t}")
  endif()
  list(APPEND TERRAMAP_MODULE_TARGETS ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${m}
    # Only used when BUILD_SHARED_LIBS=ON: libterramap_core.so.0.1.0, SONAME libterramap_core.so.0.1
    # (0.x: the ABI may change with every minor version).
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  add_library(terramap::${m} ALIAS ${t})  # the same names inside this build (add_subdirectory users)
endforeach()
set_target_properties(terramap_pcl PROPERTIES EXPORT_NAME pcl)
# The public headers are C++17: a consumer gets the flag from the targets.
target_compile_features(terramap_core PUBLIC cxx_std_17)

# terramap::terramap: every module.
add_library(terramap_umbrella INTERFACE)
set_target_properties(terramap_umbrella PROPERTIES EXPORT_NAME terramap)
target_link_libraries(terramap_umbrella INTERFACE ${TERRAMAP_MODULE_TARGETS})
add_library(terramap::terramap ALIAS terramap_umbrella)

get_target_property(_terramap_core_type terramap_core TYPE)
if(_terramap_core_type STREQUAL "SHARED_LIBRARY")
  set(TERRAMAP_SHARED_LIBS ON)
  # Installed libraries and executable find each other relative to themselves.
  file(RELATIVE_PATH _terramap_bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
  set_target_properties(${TERRAMAP_MODULE_TARGETS} PROPERTIES INSTALL_RPATH "$ORIGIN")
  if(TARGET terramap)
    set_target_properties(terramap PROPERTIES INSTALL_RPATH "$ORIGIN/${_terramap_bin_to_lib}")
  endif()
else()
  set(TERRAMAP_SHARED_LIBS OFF)
endif()

# Libraries the executable links that are not part of the package (no public headers
# installed): static ones are inside the executable; shared ones are installed beside the modules.
set(TERRAMAP_INTERNAL_TARGETS)
foreach(t terramap_report terramap_viewer_scene)
  if(TARGET ${t})
    get_target_property(_type ${t} TYPE)
    if(_type STREQUAL "SHARED_LIBRARY")
      list(APPEND TERRAMAP_INTERNAL_TARGETS ${t})
      set_target_properties(${t} PROPERTIES INSTALL_RPATH "$ORIGIN"
        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
    endif()
  endif()
endforeach()
if(TERRAMAP_INTERNAL_TARGETS)
  install(TARGETS ${TERRAMAP_INTERNAL_TARGETS} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    COMPONENT Runtime NAMELINK_SKIP)
endif()

if(TARGET terramap)
  install(TARGETS terramap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
endif()
# The camera module (apps/CMakeLists.txt): beside the viewer module in <prefix>/lib/terramap, where
# the executable looks for it (apps/module.cpp). With shared libraries it finds them from there.
if(TARGET terramap_camera)
  if(TERRAMAP_SHARED_LIBS)
    file(RELATIVE_PATH _terramap_module_to_lib /lib/terramap /${CMAKE_INSTALL_LIBDIR})
    set_target_properties(terramap_camera PROPERTIES INSTALL_RPATH "$ORIGIN/${_terramap_module_to_lib}")
  endif()
  install(TARGETS terramap_camera LIBRARY DESTINATION lib/terramap COMPONENT Runtime)
endif()
install(TARGETS ${TERRAMAP_MODULE_TARGETS} terramap_pcl terramap_umbrella EXPORT terramapTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Runtime NAMELINK_COMPONENT Development
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development)

# Public headers: <module>/include/terramap/<module>/*.hpp -> include/terramap/<module>/
foreach(dir lib/core lib/io lib/geometry lib/learning lib/vision lib/observe lib/mapping lib/pipeline lib/sim filters features registration)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    COMPONENT Development FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()

# Shipped data: share/terramap/{models,calib,pipelines}, found by the installed executable
# relative to itself (apps/cli.cpp dataDir()).
set(TERRAMAP_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/terramap)
foreach(d models calib pipelines)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/data/${d})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/${d} DESTINATION ${TERRAMAP_INSTALL_DATADIR} COMPONENT Runtime)
  endif()
endforeach()
if(EXISTS ${PROJECT_SOURCE_DIR}/data/README.md)
  install(FILES ${PROJECT_SOURCE_DIR}/data/README.md DESTINATION ${TERRAMAP_INSTALL_DATADIR} COMPONENT Runtime)
endif()

# find_dependency() lines for terramapConfig.cmake, from what the exported targets link: their
# public dependencies, and with static libraries the private ones too (a consumer links them).
set(_terramap_pcl_components)
set(_terramap_opencv_components)
set(_terramap_packages)
foreach(t IN LISTS TERRAMAP_MODULE_TARGETS ITEMS terramap_pcl)
  get_target_property(_type ${t} TYPE)
  if(_type STREQUAL "STATIC_LIBRARY")
    get_target_property(_libs ${t} LINK_LIBRARIES)
  else()
    get_target_property(_libs ${t} INTERFACE_LINK_LIBRARIES)
  endif()
  if(NOT _libs)
    continue()
  endif()
  foreach(l IN LISTS _libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
    if(l MATCHES "^terramap_")
    elseif(l MATCHES "^pcl_(.+)$")
      list(APPEND _terramap_pcl_components ${CMAKE_MATCH_1})
    elseif(l MATCHES "^opencv_(.+)$")
      list(APPEND _terramap_opencv_components ${CMAKE_MATCH_1})
    elseif(l MATCHES "^Eigen3::")
      list(APPEND _terramap_packages Eigen3)
    elseif(l MATCHES "^CGAL::")
      list(APPEND _terramap_packages CGAL)
    elseif(l MATCHES "^libsvm::")
      list(APPEND _terramap_packages libsvm)
    elseif(l STREQUAL "yaml-cpp" OR l MATCHES "^yaml-cpp::")
      list(APPEND _terramap_packages yaml-cpp)
    elseif(l MATCHES "^PNG::")
      list(APPEND _terramap_packages PNG)
    elseif(l MATCHES "^JPEG::")
      list(APPEND _terramap_packages JPEG)
    elseif(l MATCHES "^BZip2::")
      list(APPEND _terramap_packages BZip2)
    elseif(l MATCHES "^SQLite::")
      list(APPEND _terramap_packages SQLite3)
    elseif(l STREQUAL "lz4" OR l STREQUAL "zstd")
      # system libraries linked by their names (liblz4-dev has no CMake package in Debian 12;
      # libzstd-dev's is not found without extra hints)
    else()
      message(FATAL_ERROR "terramapInstall.cmake: ${t} links '${l}'; teach terramapConfig.cmake to find it")
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES _terramap_pcl_components)
list(REMOVE_DUPLICATES _terramap_opencv_components)
list(REMOVE_DUPLICATES _terramap_packages)
set(TERRAMAP_FIND_DEPENDENCIES "")
if("Eigen3" IN_LIST _terramap_packages)
  string(APPEND TERRAMAP_FIND_DEPENDENCIES "find_dependency(Eigen3 NO_MODULE)\n")
endif()
if(_terramap_pcl_components)
  list(JOIN _terramap_pcl_components " " _c)
  string(REGEX MATCH "^[0-9]+\\.[0-9]+" _v "${PCL_VERSION}")
  string(APPEND TERRAMAP_FIND_DEPENDENCIES "find_dependency(PCL ${_v} COMPONENTS ${_c})\n")
endif()
if(_terramap_opencv_components)
  list(JOIN _terramap_opencv_components " " _c)
  string(APPEND TERRAMAP_FIND_DEPENDENCIES "find_dependency(OpenCV COMPONENTS ${_c})\n")
endif()
foreach(p CGAL libsvm yaml-cpp PNG JPEG BZip2 SQLite3)
  if(p IN_LIST _terramap_packages)
    string(APPEND TERRAMAP_FIND_DEPENDENCIES "find_dependency(${p})\n")
  endif()
endforeach()

# The CMake package.
install(EXPORT terramapTargets NAMESPACE terramap:: FILE terramapTargets.cmake
  DESTINATION ${TERRAMAP_INSTALL_CMAKEDIR} COMPONENT Development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/terramapConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/terramapConfig.cmake
  INSTALL_DESTINATION ${TERRAMAP_INSTALL_CMAKEDIR}
  PATH_VARS TERRAMAP_INSTALL_DATADIR)
# 0.x: a consumer asking for 0.1 gets 0.1.y only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/terramapConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/terramapConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/terramapConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/Findlibsvm.cmake
  DESTINATION ${TERRAMAP_INSTALL_CMAKEDIR} COMPONENT Development)

# Debian packages (scripts/package): terramap (executable + data; Depends from dpkg-shlibdeps)
# and terramap-dev (libraries, headers, CMake package; Depends on the -dev packages that
# terramapConfig.cmake looks for).
set(CPACK_PACKAGE_NAME terramap)
set(CPACK_PACKAGE_VENDOR "terramap")
set(CPACK_PACKAGE_CONTACT "terramap maintainers <terramap@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "LIDAR and camera ground segmentation toolkit over PCL")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
# Every install component: Runtime, Development, and the viewer module of lib/viewer
# (installed without a component: "Unspecified"; or "Viewer") as terramap-viewer, so that only
# `terramap view` users get PCL visualization / VTK / Qt.
get_cmake_property(CPACK_COMPONENTS_ALL COMPONENTS)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME terramap)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME terramap-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "terramap (= ${PROJECT_VERSION}), cmake (>= 3.16), libpcl-dev (>= 1.13), libeigen3-dev, libcgal-dev, libopencv-dev, libsvm-dev, libyaml-cpp-dev, libpng-dev, libjpeg-dev, libbz2-dev, liblz4-dev, libzstd-dev, libsqlite3-dev")
if(TERRAMAP_SHARED_LIBS)
  set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SHLIBDEPS OFF)
endif()
foreach(c UNSPECIFIED VIEWER)
  set(CPACK_DEBIAN_${c}_PACKAGE_NAME terramap-viewer)
  set(CPACK_DEBIAN_${c}_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_${c}_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_${c}_PACKAGE_DEPENDS "terramap (= ${PROJECT_VERSION})")
  set(CPACK_COMPONENT_${c}_DESCRIPTION "the 3-D viewer module of terramap view (PCL visualization, VTK)")
endforeach()
# The Python package (python/, component "python") as python3-terramap: the module finds the
# shipped models in terramap's share/terramap.
set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-terramap)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "terramap (= ${PROJECT_VERSION}), python3 (>= 3.11), python3-numpy")
set(CPACK_COMPONENT_PYTHON_DESCRIPTION "the terramap Python module: import terramap, numpy arrays in and out")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "the terramap command and its shipped models and calibrations")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION "terramap libraries, headers and CMake package (find_package(terramap))")
include(CPack)
