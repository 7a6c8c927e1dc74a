find_package(PNG REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(vantage_app STATIC vantage/Job.cpp vantage/SceneConfig.cpp vantage/Inspection.cpp vantage/Calibration.cpp vantage/Output.cpp vantage/OutputFolder.cpp
  vantage/Faces.cpp vantage/Bench.cpp vantage/BenchApproach.cpp vantage/BenchKinds.cpp vantage/BenchSummary.cpp vantage/LimitsConfig.cpp vantage/Exports.cpp
  vantage/Pictures.cpp vantage/Html.cpp vantage/StageStop.cpp vantage/Viewer.cpp vantage/ViewerScript.cpp)
# Linked into the Python module too: position-independent.
set_target_properties(vantage_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(vantage_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vantage)
target_link_libraries(vantage_app PUBLIC vantage_framework vantage_planning PRIVATE PNG::PNG PkgConfig::OSMESA vantage_warnings)

# The 3-D viewer of report.html (docs/report.md): tools/viewer/src bundled with three.js by
# esbuild, both from npm (tools/viewer/package-lock.json; tools/bootstrap runs `npm ci` there),
# and linked into the program as data (vantage/ViewerScript.cpp).
if(VANTAGE_VIEWER)
  set(_viewer ${PROJECT_SOURCE_DIR}/tools/viewer)
  find_program(VANTAGE_NODE node)
  if(NOT VANTAGE_NODE OR NOT EXISTS ${_viewer}/node_modules/three/package.json OR NOT EXISTS ${_viewer}/node_modules/.bin/esbuild)
    message(FATAL_ERROR "The report's 3-D viewer is built from tools/viewer with Node.js and npm's three.js and esbuild, "
      "which are not installed there: run tools/bootstrap (it runs `npm ci` in tools/viewer), or configure with "
      "-DVANTAGE_VIEWER=OFF for reports without the 3-D view")
  endif()
  file(GLOB _viewer_sources CONFIGURE_DEPENDS ${_viewer}/src/*.js)
  set(_bundle ${CMAKE_CURRENT_BINARY_DIR}/viewer/viewer.js)
  add_custom_command(OUTPUT ${_bundle}
    COMMAND ${_viewer}/node_modules/.bin/esbuild ${_viewer}/src/viewer.js --bundle --minify --format=iife
            --target=es2020 --legal-comments=eof --log-level=warning --outfile=${_bundle}
    DEPENDS ${_viewer_sources} ${_viewer}/package-lock.json
    WORKING_DIRECTORY ${_viewer}
    COMMENT "Bundling the report's 3-D viewer (tools/viewer, three.js) with esbuild"
    VERBATIM)
  target_sources(vantage_app PRIVATE ${_bundle})
  set_source_files_properties(${_bundle} PROPERTIES HEADER_FILE_ONLY ON)
  set_source_files_properties(vantage/ViewerScript.cpp PROPERTIES OBJECT_DEPENDS ${_bundle}
    COMPILE_DEFINITIONS "VANTAGE_VIEWER_SCRIPT=\"${_bundle}\"")
endif()

# `mpirun -n K vantage run CONFIG` (docs/cli.md, "Distributed runs"): with MPI found (Debian's
# Open MPI; tools/bootstrap installs it), the program deals the expensive steps over the ranks.
# The Python module and the library stay free of MPI.
option(VANTAGE_MPI "Build vantage with MPI-distributed runs when MPI is found" ON)
add_executable(vantage vantage/main.cpp vantage/Mpi.cpp)
target_link_libraries(vantage PRIVATE vantage_app vantage_warnings)
if(VANTAGE_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(vantage PRIVATE MPI::MPI_C)
    # The C API only: mpi.h would pull in the removed C++ bindings otherwise.
    target_compile_definitions(vantage PRIVATE VANTAGE_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
    set(VANTAGE_HAVE_MPI ON CACHE INTERNAL "vantage is built with MPI")
  else()
    message(STATUS "MPI not found: vantage runs in one process (install libopenmpi-dev for mpirun)")
    set(VANTAGE_HAVE_MPI OFF CACHE INTERNAL "vantage is built with MPI")
  endif()
endif()
# The host loads plugins at run time; build them with the program.
get_property(_plugins GLOBAL PROPERTY VANTAGE_PLUGINS)
add_dependencies(vantage ${_plugins})
install(TARGETS vantage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The conformance kit needs GoogleTest (Debian's googletest; tools/bootstrap installs it).
find_package(GTest QUIET)
if(GTest_FOUND)
  add_subdirectory(conformance)
else()
  message(STATUS "GoogleTest not found: vantage-conformance (the conformance kit) is not built")
endif()

if(VANTAGE_WITH_PYTHON AND NOT VANTAGE_SANITIZE)
  add_subdirectory(python)
endif()
