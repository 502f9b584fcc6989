add_library(terramap_pipeline src/ground.cpp src/selfsup.cpp)
target_include_directories(terramap_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_pipeline PUBLIC terramap_geometry terramap_learning terramap_vision)
