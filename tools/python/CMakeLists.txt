# The Python module (docs/python.md): `vantage` in build/python, so that
#   PYTHONPATH=build/python python3 -c "import vantage"
# works after tools/bootstrap; installed with the rest under lib/python3/dist-packages.
# Debian's interpreter, where Debian's numpy, pytest and matplotlib are: a pyenv or virtualenv
# python3 earlier on PATH has none of them (-DPython3_EXECUTABLE=... chooses another).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
set(VANTAGE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/vantage)
pybind11_add_module(vantage_python MODULE src/Module.cpp)
set_target_properties(vantage_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${VANTAGE_PYTHON_DIR}
  INSTALL_RPATH "$ORIGIN/../../..")
target_link_libraries(vantage_python PRIVATE vantage_app vantage_planning vantage_warnings)
# GCC 12 reports -Wnull-dereference inside libstdc++ as inlined into pybind11's instance
# registry (its unordered_map of Python objects): not this code's.
set_source_files_properties(src/Module.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
# The package's Python files beside the extension, copied when they change.
set(_py vantage/__init__.py)
foreach(f ${_py})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()
get_property(_plugins GLOBAL PROPERTY VANTAGE_PLUGINS)
add_dependencies(vantage_python ${_plugins})
set(VANTAGE_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/vantage)
install(TARGETS vantage_python LIBRARY DESTINATION ${VANTAGE_PYTHON_INSTALL_DIR})
install(FILES ${_py} DESTINATION ${VANTAGE_PYTHON_INSTALL_DIR})
# For the tests (tests/CMakeLists.txt): the interpreter the module was built for.
set(VANTAGE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the Python the module is built for")
