# `import focustune`: the Python module (pybind11), a front end like the command, over the same
# layers. Built when Debian's pybind11-dev is there (tools/setup.sh installs it).
# Debian's python3 (its numpy and pytest run the tests), found through CMake's FindPython rather
# than pybind11's older probe, which trips over pyenv shims.
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the Python module is not built (apt install pybind11-dev)")
  return()
endif()
focustune_layer(python KIND MODULE TARGET focustune_python
  DEPENDS backbone common gpu image io jobs localize mapping
  PRIVATE_LIBRARIES pybind11::module)
pybind11_extension(focustune_python)
set_target_properties(focustune_python PROPERTIES OUTPUT_NAME focustune LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
