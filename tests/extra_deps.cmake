# Extra libraries of individual suites (included by tests/CMakeLists.txt).

# test_mesa compares against Mesa's software accumulation buffer through
# OSMesa (Debian: libosmesa6-dev). Without it the suite is built with
# ACCUMCL_HAVE_OSMESA=0 and skips, saying why.
if(TARGET test_mesa)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
  endif()
  if(OSMESA_FOUND)
    target_link_libraries(test_mesa PRIVATE PkgConfig::OSMESA)
    target_compile_definitions(test_mesa PRIVATE ACCUMCL_HAVE_OSMESA=1)
  else()
    message(STATUS "OSMesa not found: test_mesa will skip (install libosmesa6-dev)")
    target_compile_definitions(test_mesa PRIVATE ACCUMCL_HAVE_OSMESA=0)
  endif()
endif()
