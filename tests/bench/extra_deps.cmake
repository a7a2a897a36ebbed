# Extra libraries of individual benchmarks (included by tests/bench/CMakeLists.txt).

# bench_accum times Mesa's glAccum through OSMesa beside the kernels when
# OSMesa is installed (Debian: libosmesa6-dev); without it that row is left out.
if(TARGET bench_accum)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
  endif()
  if(OSMESA_FOUND)
    target_link_libraries(bench_accum PRIVATE PkgConfig::OSMESA)
    target_compile_definitions(bench_accum PRIVATE ACCUMCL_HAVE_OSMESA=1)
  else()
    target_compile_definitions(bench_accum PRIVATE ACCUMCL_HAVE_OSMESA=0)
  endif()
  target_link_libraries(bench_accum PRIVATE Threads::Threads)
endif()
