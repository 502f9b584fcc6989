# The Python module `terramap` (python/terramap/__init__.py over _terramap, src/module.cpp, and
# _terramap_camera, src/camera.cpp, the camera pipelines, imported on first use): a thin
# pybind11 layer over the library's Params / Result APIs. Built into <build>/python/terramap (put
# <build>/python on PYTHONPATH to use it from the tree) and installed into the interpreter's
# dist-packages under the prefix (TERRAMAP_PYTHON_DIR). Needs Debian python3-dev, pybind11-dev and,
# for its tests, python3-numpy (scripts/setup). Not built under the sanitizers or libFuzzer (an
# instrumented module cannot load into the plain interpreter).
# Debian's interpreter (its python3-numpy, its dist-packages), not one found earlier on PATH (pyenv).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "terramap: Python module not built (needs python3-dev and pybind11-dev: scripts/setup)")
  return()
endif()

pybind11_add_module(terramap_python MODULE NO_EXTRAS src/module.cpp)  # no LTO: a fast build
set_target_properties(terramap_python PROPERTIES OUTPUT_NAME _terramap
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/terramap)
target_link_libraries(terramap_python PRIVATE terramap_pipeline terramap_io)
target_compile_definitions(terramap_python PRIVATE TERRAMAP_VERSION="${PROJECT_VERSION}"
  TERRAMAP_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
# The camera pipelines: a second module, loaded on first use (OpenCV stays out of `import terramap`).
pybind11_add_module(terramap_python_camera MODULE NO_EXTRAS src/camera.cpp)
set_target_properties(terramap_python_camera PROPERTIES OUTPUT_NAME _terramap_camera
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/terramap)
target_link_libraries(terramap_python_camera PRIVATE terramap_simfolders terramap_selfsup terramap_rgbd terramap_mapping terramap_observe terramap_vision
  terramap_image terramap_pipeline terramap_io)
target_compile_definitions(terramap_python_camera PRIVATE TERRAMAP_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
add_dependencies(terramap_python_camera terramap_python)

# The package's Python files beside the module in the build tree.
set(_terramap_py ${CMAKE_CURRENT_SOURCE_DIR}/terramap/__init__.py)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/terramap/__init__.py DEPENDS ${_terramap_py}
  COMMAND ${CMAKE_COMMAND} -E copy ${_terramap_py} ${CMAKE_BINARY_DIR}/python/terramap/__init__.py)
add_custom_target(terramap_python_files ALL DEPENDS ${CMAKE_BINARY_DIR}/python/terramap/__init__.py)

# Debian's interpreter reads <prefix>/lib/python3/dist-packages for /usr (packages) and
# /usr/local/lib/python3.X/dist-packages for a local install.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_terramap_pydir "lib/python3/dist-packages")
else()
  set(_terramap_pydir "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
endif()
set(TERRAMAP_PYTHON_DIR "${_terramap_pydir}" CACHE STRING "Install folder of the terramap Python package (relative to the prefix)")
install(TARGETS terramap_python terramap_python_camera LIBRARY DESTINATION ${TERRAMAP_PYTHON_DIR}/terramap COMPONENT python)
install(FILES ${_terramap_py} DESTINATION ${TERRAMAP_PYTHON_DIR}/terramap COMPONENT python)

if(TERRAMAP_BUILD_TESTS AND TARGET terramap)
  # pytest (Debian python3-pytest; the tests are unittest cases, which it runs); no cache in the source tree.
  add_test(NAME Python.Module COMMAND ${Python3_EXECUTABLE} -m pytest -p no:cacheprovider -q -rs test_terramap.py test_camera.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TERRAMAP_EXE=$<TARGET_FILE:terramap>;TERRAMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR};TERRAMAP_DATA=;TERRAMAP_BAG_FIXTURES=${CMAKE_BINARY_DIR}/bag-fixtures")
endif()
