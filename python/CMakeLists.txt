# Python bindings (pybind11 from Debian) of the library API: `import sightline`.
#
# Built against Debian's interpreter (/usr/bin/python3 by default, never a pyenv or virtualenv
# one first on PATH): pass -DPython_EXECUTABLE=... to choose another. The module links the static
# sightline libraries, which are therefore compiled as position-independent code when the
# bindings are on.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bindings are built for")
set(PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE FILEPATH "pybind11's name for Python_EXECUTABLE"
  FORCE)
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(Python_FOUND AND pybind11_FOUND)
  set(sightline_python_default ON)
else()
  set(sightline_python_default OFF)
endif()
option(SIGHTLINE_BUILD_PYTHON "Build the Python bindings (needs pybind11 and Python 3 headers)"
  ${sightline_python_default})
if(NOT SIGHTLINE_BUILD_PYTHON)
  return()
endif()
if(NOT (Python_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "SIGHTLINE_BUILD_PYTHON needs pybind11-dev and python3-dev "
    "(Python: ${Python_FOUND}, pybind11: ${pybind11_FOUND}); or pass -DSIGHTLINE_BUILD_PYTHON=OFF")
endif()
message(STATUS "sightline Python bindings for ${Python_EXECUTABLE} (${Python_VERSION})")

set(sightline_python_libraries sightline_geometry sightline_planning sightline_perception
  sightline_files)
set_target_properties(${sightline_python_libraries} PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The package in the build tree: build/.../python/sightline/{__init__.py, _sightline*.so}, so that
# PYTHONPATH=build/.../python imports it without installing.
set(sightline_python_package ${CMAKE_CURRENT_BINARY_DIR}/sightline)
pybind11_add_module(sightline_python MODULE NO_EXTRAS
  src/module.cpp
  src/geometry_bindings.cpp
  src/planning_bindings.cpp
  src/planners_bindings.cpp
  src/files_bindings.cpp
)
set_target_properties(sightline_python PROPERTIES
  OUTPUT_NAME _sightline
  LIBRARY_OUTPUT_DIRECTORY ${sightline_python_package})
if(TARGET sightline_viewer)  # apps/viewer: write_viewer, ViewerPath
  target_sources(sightline_python PRIVATE src/viewer_bindings.cpp)
  target_compile_definitions(sightline_python PRIVATE SIGHTLINE_PYTHON_VIEWER=1)
  list(APPEND sightline_python_libraries sightline_viewer)
  set_target_properties(sightline_viewer PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
target_link_libraries(sightline_python PRIVATE ${sightline_python_libraries})
# The libraries' symbols stay inside the module (only PyInit__sightline is exported).
target_link_options(sightline_python PRIVATE -Wl,--exclude-libs,ALL)
sightline_configure_target(sightline_python)
# pybind11's headers come in as SYSTEM includes; its casters trip -Wshadow in our lambdas.
target_compile_options(sightline_python PRIVATE -Wno-shadow)

set(sightline_python_sources __init__.py)
foreach(f ${sightline_python_sources})
  configure_file(sightline/${f} ${sightline_python_package}/${f} COPYONLY)
endforeach()

# Installed into a site-packages folder under the prefix: PYTHONPATH=PREFIX/<this> imports it.
set(SIGHTLINE_PYTHON_INSTALL_DIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
  CACHE STRING "Where the sightline package is installed, relative to the prefix")
install(TARGETS sightline_python LIBRARY DESTINATION ${SIGHTLINE_PYTHON_INSTALL_DIR}/sightline
  COMPONENT python)
install(FILES sightline/__init__.py DESTINATION ${SIGHTLINE_PYTHON_INSTALL_DIR}/sightline
  COMPONENT python)

if(SIGHTLINE_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
    RESULT_VARIABLE sightline_pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(sightline_pytest_missing)
    message(WARNING "python3-pytest or python3-numpy missing: the Python tests are not registered")
  else()
    add_test(NAME PythonBindings
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(PythonBindings PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SIGHTLINE_CLI=$<TARGET_FILE:sightline>;SIGHTLINE_SOURCE_DIR=${PROJECT_SOURCE_DIR};SIGHTLINE_BUILD_DIR=${PROJECT_BINARY_DIR};SIGHTLINE_PYTHON_INSTALL_DIR=${SIGHTLINE_PYTHON_INSTALL_DIR};PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 900)
  endif()
endif()
