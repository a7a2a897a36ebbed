# Extra libraries of individual benchmarks (included by tests/bench/CMakeLists.txt).

# bench_accum times Mesa's glAccum through OSMesa beside the kernels when
# OSMesa is installed; without it that row is left out.
if(TARGET bench_accum)
  accumcl_use_osmesa(bench_accum)
  target_link_libraries(bench_accum PRIVATE Threads::Threads)
endif()

# bench_resample's start-up floor: a program linked against OpenImageIO only
# (resample_oiio_floor.cpp), timed beside a two-frame `accumcl resample`.
if(TARGET bench_resample)
  add_executable(bench_resample_oiio_floor ${CMAKE_CURRENT_SOURCE_DIR}/resample_oiio_floor.cpp)
  target_link_libraries(bench_resample_oiio_floor PRIVATE PkgConfig::OIIO)
  add_dependencies(bench_resample bench_resample_oiio_floor)
  target_compile_definitions(bench_resample PRIVATE
    ACCUMCL_OIIO_FLOOR_PATH="$<TARGET_FILE:bench_resample_oiio_floor>")
endif()

# bench_mesh_raster times llvmpipe (OSMesa) drawing the same triangles and
# glAccum-ing the same passes in the same run.
if(TARGET bench_mesh_raster)
  accumcl_use_osmesa(bench_mesh_raster)
endif()
