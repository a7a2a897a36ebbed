find_package(GTest REQUIRED)
include(GoogleTest)

# Shared helpers: the OpenCL fixture and a runner for the `accumcl` command.
add_library(accumcl_testing INTERFACE)
target_include_directories(accumcl_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accumcl_testing INTERFACE accumcl::accumcl GTest::gtest GTest::gtest_main)
target_compile_definitions(accumcl_testing INTERFACE
  ACCUMCL_CLI_PATH="$<TARGET_FILE:accumcl_cli>"
  ACCUMCL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ACCUMCL_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  # Kernels in tests that #include <Random123/philox.h> pass
  # "-I" ACCUMCL_RANDOM123_INCLUDE_DIR themselves: the library adds no -I.
  ACCUMCL_RANDOM123_INCLUDE_DIR="${RANDOM123_INCLUDE_DIR}")
target_include_directories(accumcl_testing INTERFACE ${RANDOM123_INCLUDE_DIR})

# One executable per suite, tests/test_<name>.cpp. Extra libraries a suite
# needs are set below by name.
file(GLOB ACCUMCL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS ACCUMCL_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE accumcl_testing)
  add_dependencies(${name} accumcl_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

# Suites with extra dependencies.
include(${CMAKE_CURRENT_SOURCE_DIR}/extra_deps.cmake OPTIONAL)

if(ACCUMCL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Refactoring guard: renders of every example scene, filter, path and format
# stay bit-identical to the checksums recorded in tests/golden/.
# Exit status 77: no checksums recorded for this device, a skip (not a pass).
# The sanitizer build leaves out the mpirun cases (see test_mpi below).
if(CMAKE_CXX_FLAGS MATCHES "fsanitize=address")
  set(ACCUMCL_GOLDEN_ARGS --no-mpi)
endif()
add_test(NAME GoldenRenders.BitIdenticalToRecordedChecksums
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/render_checksums.sh $<TARGET_FILE:accumcl_cli>
                 ${ACCUMCL_GOLDEN_ARGS})
set_tests_properties(GoldenRenders.BitIdenticalToRecordedChecksums PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

# The record layout shared by the host and the kernels: a field added to a
# block without its count must fail to compile.
add_test(NAME ObjectRecords.AddedFieldWithoutItsCountFailsToCompile
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/tmp/record_layout
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/objects/record_layout_probe.cmake)

# accumcl under mpirun (tests/mpi/, docs/cluster.md), where CMake found MPI.
# Not in sanitizer builds (the asan preset): mpirun's ranks would run with
# LeakSanitizer over Open MPI's own uninstrumented libraries
# (docs/sanitizers.md); the arithmetic of the split is tested there in one
# process (test_split).
if(CMAKE_CXX_FLAGS MATCHES "fsanitize=address")
  message(STATUS "accumcl: the mpirun tests are left out of this sanitizer build (docs/sanitizers.md)")
elseif(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(test_mpi ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_mpi.cpp)
  target_link_libraries(test_mpi PRIVATE accumcl_testing)
  target_compile_definitions(test_mpi PRIVATE ACCUMCL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi accumcl_cli)
  gtest_discover_tests(test_mpi DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()

# A copy of the command with a test-only integrator kind linked beside its
# own sources (tests/integrators/host_kind.cpp): test_integrator_kinds runs
# `render --integrate host` through it, to show that a registered kind needs
# no edit anywhere else.
add_executable(accumcl_host_kind ${ACCUMCL_CLI_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/integrators/host_kind.cpp)
target_link_libraries(accumcl_host_kind PRIVATE accumcl::accumcl CLI11::CLI11)
if(MPI_CXX_FOUND)
  target_compile_definitions(accumcl_host_kind PRIVATE ACCUMCL_HAVE_MPI=1)
  target_link_libraries(accumcl_host_kind PRIVATE MPI::MPI_CXX)
endif()
add_dependencies(test_integrator_kinds accumcl_host_kind)
target_compile_definitions(test_integrator_kinds PRIVATE
  ACCUMCL_HOST_KIND_CLI_PATH="$<TARGET_FILE:accumcl_host_kind>")
