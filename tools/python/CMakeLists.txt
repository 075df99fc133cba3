# tools/python: the `uavsim` Python package (pybind11 bindings + pure Python), built into
# build/python/uavsim/ so that `PYTHONPATH=build/python python3 -c "import uavsim"` works:
#   build/python/uavsim/_uavsim*.so   the extension (tools/python/src/)
#   build/python/uavsim/*.py          copied from tools/python/uavsim/ (re-copied when they change)
# Off with -DUAVSIM_PYTHON=OFF.
if(NOT UAVSIM_PYTHON)
  return()
endif()

# Debian's interpreter is the one with numpy, pytest and h5py; a pyenv or venv python3 earlier on
# PATH usually has none of them, so /usr/bin/python3 is taken unless Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the uavsim module is built for")
endif()
find_package(Python3 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
# Python3 found first: pybind11 builds against that interpreter (FindPython mode)
find_package(pybind11 CONFIG REQUIRED)

set(UAVSIM_PY_DIR ${CMAKE_BINARY_DIR}/python/uavsim)

# NO_EXTRAS: no LTO and no strip, so the module builds like the rest of the tree (warnings
# included) and a debugger sees its symbols
pybind11_add_module(_uavsim MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/py_controller.cpp
  src/py_simulator.cpp
  src/py_check.cpp)
# uavsim_cli for its plugin loader (load_plugin), the same code path as `--plugin`
target_link_libraries(_uavsim PRIVATE uavsim_sim uavsim_cli)
target_compile_definitions(_uavsim PRIVATE UAVSIM_VERSION="${PROJECT_VERSION}")
if(UAVSIM_RENDER)
  target_link_libraries(_uavsim PRIVATE uavsim_render)
  target_compile_definitions(_uavsim PRIVATE UAVSIM_WITH_RENDER=1)
endif()
set_target_properties(_uavsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${UAVSIM_PY_DIR})

# the pure-Python part, copied file by file so an edit is picked up by the next build
file(GLOB UAVSIM_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uavsim/*.py)
set(UAVSIM_PY_COPIES)
foreach(src ${UAVSIM_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${UAVSIM_PY_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${UAVSIM_PY_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${UAVSIM_PY_DIR}/${name}
    DEPENDS ${src}
    COMMENT "python: uavsim/${name}")
  list(APPEND UAVSIM_PY_COPIES ${UAVSIM_PY_DIR}/${name})
endforeach()
add_custom_target(uavsim_python ALL DEPENDS ${UAVSIM_PY_COPIES})
add_dependencies(_uavsim uavsim_python)
