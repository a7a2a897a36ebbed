cmake_minimum_required(VERSION 3.21)
project(accumcl VERSION 0.1.0 DESCRIPTION "OpenCL emulation of accumulation-buffer and T-buffer motion blur" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ACCUMCL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ACCUMCL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# libFuzzer targets of tests/fuzz/ (clang only; `make fuzz`, docs/sanitizers.md).
option(ACCUMCL_FUZZ "Build the libFuzzer targets (clang), everything with ASan + UBSan" OFF)
# MPI (docs/cluster.md): render, study and resample distributed over the
# ranks of mpirun/srun when an MPI is found; without one the command is the
# same, single-process, and refuses --mpi.
option(ACCUMCL_MPI "Build MPI support when an MPI library is found" ON)
# The Python package `import accumcl` (python/, docs/python.md): pybind11 and
# Python's headers (pybind11-dev, python3-dev). The default preset turns it on.
option(ACCUMCL_PYTHON "Build the Python extension module (python/)" OFF)

include(GNUInstallDirs)

find_package(OpenCLHeaders REQUIRED)
find_package(OpenCLHeadersCpp REQUIRED)
find_package(OpenCL REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# zlib: the CRC-32 that checks a PNG's chunks before libpng decodes them (image_io.cpp).
find_package(ZLIB REQUIRED)
# OpenImageIO through pkg-config, not find_package(OpenImageIO CONFIG): on
# Debian 12 the CMake config is found, but its imported target lists
# /usr/include/opencv4 as an include directory, which exists only with
# libopencv-core-dev installed, so the generate step fails. The pkg-config
# file is sound.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Random123: the host's Philox (host/src/random.cpp); no shipped kernel
# includes it, so no include path goes into the kernel build options.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# 3D scenes' meshes: glTF 2.0 (tinygltf) and Wavefront OBJ (tinyobjloader).
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
# libspng: resample's PNG decoder (its hot path); OpenImageIO reads everything else.
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
if(ACCUMCL_MPI)
  # Only the C API is used (from C++): no C++ bindings.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  message(STATUS "accumcl: MPI on (MPI ${MPI_CXX_VERSION}, launcher ${MPIEXEC_EXECUTABLE})")
elseif(ACCUMCL_MPI)
  message(STATUS "accumcl: MPI off (no MPI found: install libopenmpi-dev openmpi-bin, or `make deps`)")
else()
  message(STATUS "accumcl: MPI off (ACCUMCL_MPI=OFF)")
endif()

add_compile_options(-Wall -Wextra)
if(ACCUMCL_FUZZ)
  # Coverage for libFuzzer in every object; the targets link -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- kernels embedded as raw strings --------------------------------------
# Embedded by their path under kernels/ ("raster.cl", "objects/fence.cl"),
# with the record layout header the host compiles too ("object_records.h").
file(GLOB_RECURSE ACCUMCL_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.h)
list(APPEND ACCUMCL_KERNEL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/host/include/accumcl/object_records.h)
set(ACCUMCL_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${ACCUMCL_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${ACCUMCL_EMBEDDED} "-DFILES=${ACCUMCL_KERNEL_FILES}"
          -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/kernels
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernels.cmake
  DEPENDS ${ACCUMCL_KERNEL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

# --- the library ------------------------------------------------------------
file(GLOB_RECURSE ACCUMCL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/src/*.cpp)
add_library(accumcl STATIC ${ACCUMCL_SOURCES} ${ACCUMCL_EMBEDDED})
add_library(accumcl::accumcl ALIAS accumcl)
# The accumulation-buffer references must equal the kernels bit for bit: no a*b+c -> FMA.
set_source_files_properties(host/src/accum_buffer.cpp host/src/reference_accum.cpp host/src/tbuffer.cpp
  host/src/mesh_raster.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set_target_properties(accumcl PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME accumcl)
target_include_directories(accumcl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/host/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(accumcl PRIVATE ${RANDOM123_INCLUDE_DIR})
# host/src/exact.cpp compiles the shared C of kernels/exact*.h as its reference,
# every object type's kernels/exact/NAME.h through a generated list.
file(GLOB ACCUMCL_EXACT_TYPES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/kernels
     ${CMAKE_CURRENT_SOURCE_DIR}/kernels/exact/*.h)
set(ACCUMCL_EXACT_INCLUDES "// Generated by CMakeLists.txt from kernels/exact/*.h; do not edit.\n")
foreach(h IN LISTS ACCUMCL_EXACT_TYPES)
  string(APPEND ACCUMCL_EXACT_INCLUDES "#include \"${h}\"\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/exact_types.h
     CONTENT "${ACCUMCL_EXACT_INCLUDES}")
target_include_directories(accumcl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kernels
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
set_source_files_properties(host/src/exact.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-Wno-unused-parameter")
target_compile_definitions(accumcl PUBLIC
  CL_TARGET_OPENCL_VERSION=300 CL_HPP_TARGET_OPENCL_VERSION=120
  CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(accumcl
  PUBLIC OpenCL::Headers OpenCL::HeadersCpp OpenCL::OpenCL Threads::Threads
  PRIVATE PkgConfig::OIIO nlohmann_json::nlohmann_json ZLIB::ZLIB TinyGLTF::TinyGLTF
          tinyobjloader::tinyobjloader PkgConfig::SPNG)

# --- the command ------------------------------------------------------------
file(GLOB ACCUMCL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/cli/*.cpp)
add_executable(accumcl_cli ${ACCUMCL_CLI_SOURCES})
set_target_properties(accumcl_cli PROPERTIES OUTPUT_NAME accumcl)
target_link_libraries(accumcl_cli PRIVATE accumcl::accumcl CLI11::CLI11)
if(MPI_CXX_FOUND)
  # Only host/cli/mpi_session.cpp includes <mpi.h>.
  target_compile_definitions(accumcl_cli PRIVATE ACCUMCL_HAVE_MPI=1)
  target_link_libraries(accumcl_cli PRIVATE MPI::MPI_CXX)
endif()
# `accumcl filters --plot` and `accumcl study` find their Python scripts
# relative to the executable (host/cli/share_script.cpp): installed in <prefix>/share/accumcl below, and
# in the build tree in share/accumcl beside the executable, copied here.
foreach(script plot_filters.py plot_study.py)
  configure_file(examples/${script} ${CMAKE_CURRENT_BINARY_DIR}/share/accumcl/${script} COPYONLY)
endforeach()

# --- install + exported package ---------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS accumcl EXPORT accumclTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS accumcl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY host/include/accumcl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES examples/plot_filters.py examples/plot_study.py DESTINATION ${CMAKE_INSTALL_DATADIR}/accumcl)
install(EXPORT accumclTargets NAMESPACE accumcl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/accumcl)
configure_package_config_file(cmake/accumclConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/accumclConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/accumcl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/accumclConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/accumclConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/accumclConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/accumcl)

if(ACCUMCL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(ACCUMCL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(ACCUMCL_PYTHON)
  add_subdirectory(python)
endif()
