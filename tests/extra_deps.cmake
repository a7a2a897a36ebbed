# Extra libraries of individual suites (included by tests/CMakeLists.txt,
# before tests/bench/, which calls the function below too).

# Links `target` with OSMesa (Debian: libosmesa6-dev) and defines
# ACCUMCL_HAVE_OSMESA=1 when it is installed, else ACCUMCL_HAVE_OSMESA=0 so
# that the target leaves out (and says it leaves out) what needs Mesa.
function(accumcl_use_osmesa target)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OSMESA QUIET IMPORTED_TARGET GLOBAL osmesa)
  endif()
  if(OSMESA_FOUND)
    target_link_libraries(${target} PRIVATE PkgConfig::OSMESA)
    target_compile_definitions(${target} PRIVATE ACCUMCL_HAVE_OSMESA=1)
  else()
    message(STATUS "OSMesa not found: ${target} leaves out Mesa (install libosmesa6-dev)")
    target_compile_definitions(${target} PRIVATE ACCUMCL_HAVE_OSMESA=0)
  endif()
endfunction()

# test_mesa compares against Mesa's software accumulation buffer; without
# OSMesa it skips, saying why.
if(TARGET test_mesa)
  accumcl_use_osmesa(test_mesa)
endif()

# test_mesh_raster checks the fill rule against llvmpipe's coverage.
if(TARGET test_mesh_raster)
  accumcl_use_osmesa(test_mesh_raster)
endif()

# test_mesh_pipeline_mesa checks the vertex stage against Mesa's feedback mode.
if(TARGET test_mesh_pipeline_mesa)
  accumcl_use_osmesa(test_mesh_pipeline_mesa)
endif()
