add_library(terramap_learning src/svm.cpp src/metrics.cpp src/fuzzy_svm.cpp src/feature_selection.cpp src/mean_shift.cpp)
terramap_position_independent(terramap_learning)
target_include_directories(terramap_learning PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(terramap_learning SYSTEM PRIVATE ${LIBSVM_INCLUDE_DIR})
target_link_libraries(terramap_learning PUBLIC terramap_core PRIVATE libsvm::libsvm)
# OpenMP's simd pragmas only (no runtime): the mean-shift climbs' float loops vectorise.
set_source_files_properties(src/mean_shift.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
