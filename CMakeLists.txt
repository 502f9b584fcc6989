cmake_minimum_required(VERSION 3.16)
# C is needed as well as CXX: PCL's VTK/MPI config fails without it.
project(terramap VERSION 0.1.0 LANGUAGES C CXX)

option(TERRAMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TERRAMAP_BUILD_APPS "Build the terramap executable" ON)
option(TERRAMAP_BUILD_BENCH "Build Google Benchmark kernels" ON)
option(TERRAMAP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TERRAMAP_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; ASan + UBSan on the whole build)" OFF)
option(TERRAMAP_BUILD_PYTHON "Build the Python module (python/; needs python3-dev and pybind11-dev)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "No build type given; scripts/build uses Release")
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  # Debug info names source paths relative to the tree, so two checkouts (a CI clone, a second
  # work tree) share ccache entries of -g builds too (with CCACHE_BASEDIR, set by scripts/build).
  add_compile_options(-fdebug-prefix-map=${CMAKE_SOURCE_DIR}=.)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# x86-64-v2 (SSE4.2, every x86-64 CPU since about 2009) lets floor() and friends inline;
# set TERRAMAP_ARCH to "" for the plain x86-64 baseline, or to "native".
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(TERRAMAP_ARCH "x86-64-v2" CACHE STRING "-march value for x86-64 builds (empty: compiler default)")
  if(TERRAMAP_ARCH)
    add_compile_options(-march=${TERRAMAP_ARCH})
  endif()
endif()
if(TERRAMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
# Only the PCL components we use: keeps configure and link lean.
set(TERRAMAP_PCL_COMPONENTS common io filters)
find_package(PCL 1.13 REQUIRED COMPONENTS ${TERRAMAP_PCL_COMPONENTS})
find_package(CGAL REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(libsvm REQUIRED)  # cmake/Findlibsvm.cmake: libsvm::libsvm, LIBSVM_INCLUDE_DIR

# PCL through its own imported targets (pcl_common, ...: they carry PCL's include dirs and
# definitions), applied per target (never globally); exported as terramap::pcl.
add_library(terramap_pcl INTERFACE)
list(TRANSFORM TERRAMAP_PCL_COMPONENTS PREPEND pcl_ OUTPUT_VARIABLE TERRAMAP_PCL_TARGETS)
target_link_libraries(terramap_pcl INTERFACE ${TERRAMAP_PCL_TARGETS})

add_subdirectory(lib)
add_subdirectory(filters)
add_subdirectory(features)
add_subdirectory(registration)
if(TERRAMAP_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(TERRAMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TERRAMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Not under the sanitizers or libFuzzer: an instrumented module cannot load into the interpreter.
if(TERRAMAP_BUILD_PYTHON AND NOT TERRAMAP_SANITIZE AND NOT TERRAMAP_FUZZ)
  add_subdirectory(python)
endif()
# Last: tests/fuzz instruments every target defined above (see scripts/fuzz).
if(TERRAMAP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# Install rules, the CMake package find_package(terramap) and the Debian package (CPack).
include(cmake/terramapInstall.cmake)
