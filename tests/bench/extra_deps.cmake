# Extra libraries of individual benchmarks (included by tests/bench/CMakeLists.txt).

# bench_accum times Mesa's glAccum through OSMesa beside the kernels when
# OSMesa is installed; without it that row is left out.
if(TARGET bench_accum)
  accumcl_use_osmesa(bench_accum)
  target_link_libraries(bench_accum PRIVATE Threads::Threads)
endif()
