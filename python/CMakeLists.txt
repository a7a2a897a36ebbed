# The Python package `accumcl` (docs/python.md): the extension module
# accumcl._accumcl (pybind11) over the library, and the package's Python files.
#
# In-tree (-DACCUMCL_PYTHON=ON, as `make test` builds it): the package is
# assembled in <build>/python/accumcl, importable with PYTHONPATH=<build>/python.
# Under scikit-build-core (`pip install .`, pyproject.toml) the same files are
# installed into the wheel (component "python").

# Debian's interpreter, which has numpy (the first python3 on PATH may be
# another); scikit-build-core sets Python_EXECUTABLE to the one running pip.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB ACCUMCL_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The command's option classes (the same words, defaults and messages as
# `accumcl render`, `schedule`, `accum`), without its subcommands or main().
pybind11_add_module(_accumcl NO_EXTRAS ${ACCUMCL_PY_SOURCES}
  ${PROJECT_SOURCE_DIR}/host/cli/schedule_options.cpp
  ${PROJECT_SOURCE_DIR}/host/cli/buffer_options.cpp
  ${PROJECT_SOURCE_DIR}/host/cli/command.cpp)
target_include_directories(_accumcl PRIVATE ${PROJECT_SOURCE_DIR}/host/cli ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(_accumcl PRIVATE accumcl::accumcl CLI11::CLI11)
set(ACCUMCL_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/accumcl)
set_target_properties(_accumcl PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ACCUMCL_PY_PACKAGE})

file(GLOB ACCUMCL_PY_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/accumcl
     ${CMAKE_CURRENT_SOURCE_DIR}/accumcl/*.py ${CMAKE_CURRENT_SOURCE_DIR}/accumcl/*.pyi
     ${CMAKE_CURRENT_SOURCE_DIR}/accumcl/py.typed)
foreach(f IN LISTS ACCUMCL_PY_FILES)
  configure_file(accumcl/${f} ${ACCUMCL_PY_PACKAGE}/${f} COPYONLY)
endforeach()

if(SKBUILD)
  install(TARGETS _accumcl LIBRARY DESTINATION accumcl COMPONENT python)
  foreach(f IN LISTS ACCUMCL_PY_FILES)
    install(FILES accumcl/${f} DESTINATION accumcl COMPONENT python)
  endforeach()
endif()
