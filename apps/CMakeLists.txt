add_executable(terramap main.cpp cli.cpp common.cpp vision_common.cpp cmd_ground.cpp cmd_ground_train.cpp
  cmd_ground_eval.cpp cmd_selfsup.cpp cmd_visual_classify.cpp cmd_visual_eval.cpp cmd_simulate.cpp)
target_link_libraries(terramap PRIVATE terramap_pipeline terramap_io terramap_sim)
target_compile_definitions(terramap PRIVATE TERRAMAP_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
