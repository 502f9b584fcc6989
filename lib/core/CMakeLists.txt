add_library(terramap_core src/log.cpp src/interrupt.cpp src/settings.cpp src/key_value.cpp)
terramap_position_independent(terramap_core)
target_include_directories(terramap_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(terramap_core PUBLIC Eigen3::Eigen)
