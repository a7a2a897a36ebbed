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

# 3D scenes against llvmpipe (tests/bench/mesh_vs_llvmpipe.sh runs it): a
# plain program, not a Google Benchmark one, beside tests/mesa_world.cpp.
if(TARGET accumcl_mesa_world)
  add_executable(mesh_vs_llvmpipe ${CMAKE_CURRENT_SOURCE_DIR}/mesh_vs_llvmpipe.cpp)
  target_link_libraries(mesh_vs_llvmpipe PRIVATE accumcl_mesa_world)
endif()

# bench_mesh_raster times llvmpipe (OSMesa) drawing the same triangles and
# glAccum-ing the same passes in the same run.
if(TARGET bench_mesh_raster)
  accumcl_use_osmesa(bench_mesh_raster)
endif()

# bench_resample's decode table: the decoders alone, in a program linked
# against libspng and OpenEXR only (resample_decode_bare.cpp).
if(TARGET bench_resample)
  add_executable(bench_resample_decode_bare ${CMAKE_CURRENT_SOURCE_DIR}/resample_decode_bare.cpp)
  target_link_libraries(bench_resample_decode_bare PRIVATE PkgConfig::SPNG PkgConfig::OPENEXR)
  add_dependencies(bench_resample bench_resample_decode_bare)
  target_compile_definitions(bench_resample PRIVATE
    ACCUMCL_DECODE_BARE_PATH="$<TARGET_FILE:bench_resample_decode_bare>")
endif()
