# The Python package `cgdem`: the compiled module _cgdem (pybind11, the
# library of the command line) and the pure-Python parts, assembled in
# <build>/python/cgdem so that PYTHONPATH=<build>/python imports it.
set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the package is built for")
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_cgdem NO_EXTRAS src/module.cpp)
target_link_libraries(_cgdem PRIVATE cgdem_core)
target_compile_options(_cgdem PRIVATE ${CGDEM_WARNINGS} -Wno-shadow -Wno-conversion)
set(CGDEM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/cgdem)
set_target_properties(_cgdem PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CGDEM_PYTHON_DIR})
set(CGDEM_PY_SOURCES cgdem/__init__.py cgdem/rundir.py cgdem/plots.py)
foreach(f ${CGDEM_PY_SOURCES})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

# Installed where /usr/bin/python3 looks: dist-packages under /usr and
# /usr/local (Debian), site-packages elsewhere (~/.local is the user site).
execute_process(COMMAND ${PYTHON_EXECUTABLE} -c
                "import sys; print(f'{sys.version_info[0]}.{sys.version_info[1]}')"
                OUTPUT_VARIABLE CGDEM_PY_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE)
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(CGDEM_PY_DEFAULT lib/python3/dist-packages)
elseif(CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  set(CGDEM_PY_DEFAULT lib/python${CGDEM_PY_VERSION}/dist-packages)
else()
  set(CGDEM_PY_DEFAULT lib/python${CGDEM_PY_VERSION}/site-packages)
endif()
set(CGDEM_PY_INSTALL_DIR ${CGDEM_PY_DEFAULT} CACHE STRING
    "Where the package goes under the install prefix (chosen from CMAKE_INSTALL_PREFIX)")
install(TARGETS _cgdem LIBRARY DESTINATION ${CGDEM_PY_INSTALL_DIR}/cgdem)
install(FILES ${CGDEM_PY_SOURCES} DESTINATION ${CGDEM_PY_INSTALL_DIR}/cgdem)
