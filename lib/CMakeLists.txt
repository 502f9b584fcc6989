# The libraries of the executable's lean start (core, io, geometry, learning, pipeline) are
# position-independent too, so that the Python module (python/, a shared object) links them; GCC's
# -fno-semantic-interposition keeps -fPIC code as fast as the executable's default -fPIE (calls
# within a library stay direct and inlinable: nothing interposes terramap's functions).
function(terramap_position_independent target)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(geometry)
add_subdirectory(learning)
add_subdirectory(vision)
add_subdirectory(observe)
add_subdirectory(mapping)
add_subdirectory(pipeline)
add_subdirectory(sim)
add_subdirectory(report)
add_subdirectory(viewer)
