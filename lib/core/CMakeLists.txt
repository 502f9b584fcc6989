add_library(terramap_core src/log.cpp)
target_include_directories(terramap_core PUBLIC include)
target_link_libraries(terramap_core PUBLIC Eigen3::Eigen)
