# libFuzzer targets (docs/sanitizers.md): configured with clang and
# -DACCUMCL_FUZZ=ON (the top-level CMakeLists.txt then compiles everything
# with -fsanitize=fuzzer-no-link,address,undefined), built and run by
# `make fuzz` through tests/fuzz/run_fuzzers.sh. One target per
# tests/fuzz/fuzz_<name>.cpp, its seeds in tests/fuzz/corpus/<name>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ACCUMCL_FUZZ needs clang (libFuzzer): configure with "
                      "CC=clang-14 CXX=clang++-14, as `make fuzz` does")
endif()

# accum's op parser lives in the command's sources; fuzz_accum_op compiles
# cmd_accum.cpp in and links the rest of the command (not main.cpp: the
# registry it registers with is command.cpp) from here.
file(GLOB ACCUMCL_FUZZ_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/cli/*.cpp)
list(FILTER ACCUMCL_FUZZ_CLI_SOURCES EXCLUDE REGEX "/(main|cmd_accum)\\.cpp$")
add_library(accumcl_fuzz_cli STATIC ${ACCUMCL_FUZZ_CLI_SOURCES})
target_link_libraries(accumcl_fuzz_cli PUBLIC accumcl::accumcl CLI11::CLI11)

file(GLOB ACCUMCL_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(ACCUMCL_FUZZ_TARGETS)
foreach(src IN LISTS ACCUMCL_FUZZ_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE accumcl::accumcl nlohmann_json::nlohmann_json)
  list(APPEND ACCUMCL_FUZZ_TARGETS ${name})
endforeach()
target_link_libraries(fuzz_accum_op PRIVATE accumcl_fuzz_cli)
target_include_directories(fuzz_accum_op PRIVATE ${PROJECT_SOURCE_DIR}/host/cli)
add_custom_target(fuzz_targets DEPENDS ${ACCUMCL_FUZZ_TARGETS})
