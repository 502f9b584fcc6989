# The report page (terramap report): HTML and inline SVG from a run's outputs. PCL-free.
add_library(terramap_report src/report.cpp src/svg.cpp src/json.cpp)
target_include_directories(terramap_report PUBLIC include)
target_link_libraries(terramap_report PUBLIC terramap_core PRIVATE terramap_io)
