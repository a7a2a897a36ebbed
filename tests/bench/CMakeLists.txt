find_package(benchmark REQUIRED)
# One Google Benchmark program per tests/bench/bench_<name>.cpp.
file(GLOB ACCUMCL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS ACCUMCL_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE accumcl::accumcl benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${RANDOM123_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE ACCUMCL_CLI_PATH="$<TARGET_FILE:accumcl_cli>"
                                             ACCUMCL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/extra_deps.cmake OPTIONAL)
