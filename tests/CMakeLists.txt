find_package(GTest REQUIRED)
include(GoogleTest)

# vantage_add_test(name [SOURCE file]): a GoogleTest program (tests/<name>.cpp unless SOURCE is
# given), each test a ctest entry.
function(vantage_add_test name)
  cmake_parse_arguments(T "" "SOURCE" "" ${ARGN})
  if(NOT T_SOURCE)
    set(T_SOURCE ${name}.cpp)
  endif()
  add_executable(${name} ${T_SOURCE})
  target_link_libraries(${name} PRIVATE vantage_framework vantage_app GTest::gtest_main vantage_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    VANTAGE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VANTAGE_BINARY_DIR="${PROJECT_BINARY_DIR}"
    VANTAGE_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/bad-plugins"
    VANTAGE_TEST_CONSTRUCTOR_DIR="${CMAKE_CURRENT_BINARY_DIR}/constructor-plugin"
    VANTAGE_TEST_SANITIZED=$<BOOL:${VANTAGE_SANITIZE}>)
  get_property(_plugins GLOBAL PROPERTY VANTAGE_PLUGINS)
  add_dependencies(${name} ${_plugins})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

# A plugin's own tests, in plugins/<plugin>/tests/<name>.cpp: built when the plugin is.
function(vantage_add_plugin_test plugin name)
  if(TARGET ${plugin})
    vantage_add_test(${name} SOURCE ${PROJECT_SOURCE_DIR}/plugins/${plugin}/tests/${name}.cpp)
  endif()
endfunction()

vantage_add_test(test_accessibility_conformance)
# The exact check of whole blocked pixels (support/ExactPixels.h) uses CGAL's Boolean operations.
find_package(CGAL REQUIRED)
target_sources(test_accessibility_conformance PRIVATE support/ExactPixels.cpp)
target_link_libraries(test_accessibility_conformance PRIVATE CGAL::CGAL)
if(VANTAGE_SANITIZE)
  # CGAL's arrangement iterators downcast DCEL records, which UBSan's vptr check reports.
  set_source_files_properties(support/ExactPixels.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
# The planning library stands on its own: this program links it and the framework only.
vantage_add_test(test_planning)
set_property(TARGET test_planning PROPERTY LINK_LIBRARIES vantage_framework vantage_planning GTest::gtest_main vantage_warnings)
vantage_add_test(test_geometry)
set_property(TARGET test_geometry PROPERTY LINK_LIBRARIES vantage_framework vantage_planning GTest::gtest_main vantage_warnings)
vantage_add_test(test_setups)
set_property(TARGET test_setups PROPERTY LINK_LIBRARIES vantage_framework vantage_planning GTest::gtest_main vantage_warnings)
vantage_add_test(test_sequence)
set_property(TARGET test_sequence PROPERTY LINK_LIBRARIES vantage_framework vantage_planning GTest::gtest_main vantage_warnings)
vantage_add_test(test_network)
set_property(TARGET test_network PROPERTY LINK_LIBRARIES vantage_framework vantage_planning GTest::gtest_main vantage_warnings)
vantage_add_test(test_uncertainty)
set_property(TARGET test_uncertainty PROPERTY LINK_LIBRARIES vantage_framework vantage_planning GTest::gtest_main vantage_warnings)
vantage_add_test(test_solid)
vantage_add_test(test_mesh_cleaning)
vantage_add_test(test_dilation)
vantage_add_test(test_reference)
add_subdirectory(bad-plugins)
vantage_add_test(test_plugin_host)
vantage_add_test(test_abi)
get_property(_bad GLOBAL PROPERTY VANTAGE_BAD_PLUGINS)
add_dependencies(test_plugin_host ${_bad})
# The conformance kit on the tutorial's plugin, every built-in plugin and the broken ones.
if(TARGET vantage-conformance)
  vantage_add_test(test_conformance_kit)
  add_dependencies(test_conformance_kit vantage-conformance stepped-probe ${_bad})
endif()
vantage_add_test(test_config)
vantage_add_plugin_test(mesh-assimp test_mesh_loader)
vantage_add_test(test_feature_sampling)
vantage_add_test(test_cubemap)
vantage_add_test(test_set_cover)
vantage_add_test(test_set_identities)
vantage_add_test(test_inspection_job)
vantage_add_test(test_docs)
vantage_add_test(test_visibility_conformance)
vantage_add_test(test_calibration_job)
vantage_add_test(test_bench)
vantage_add_plugin_test(bent test_bent_probe)
vantage_add_plugin_test(ompl-approach test_approach)
vantage_add_plugin_test(exact-cgal test_exact)
vantage_add_test(test_face_bound)
vantage_add_test(test_robustness)
vantage_add_test(test_outputs)
# mpirun -np 2 against one process (docs/cli.md, "Distributed runs"): with MPI only.
if(VANTAGE_HAVE_MPI)
  vantage_add_test(test_distributed)
  add_dependencies(test_distributed vantage)
endif()
add_dependencies(test_robustness ${_bad})
vantage_add_plugin_test(mesh-occt test_mesh_occt)
if(TARGET test_mesh_occt)
  find_package(OpenCASCADE REQUIRED COMPONENTS FoundationClasses ModelingData ModelingAlgorithms Visualization
    ApplicationFramework DataExchange)
  # The test writes IGES and reads STEP with OpenCASCADE itself, to check the plugin against it.
  target_link_libraries(test_mesh_occt PRIVATE TKernel TKMath TKBRep TKXSBase TKSTEP TKIGES)
  target_include_directories(test_mesh_occt SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
endif()
vantage_add_plugin_test(dmis test_dmis)
vantage_add_test(test_pictures_html)
find_package(PNG REQUIRED)
target_link_libraries(test_pictures_html PRIVATE PNG::PNG)
if(VANTAGE_VIEWER)
  # The 3-D view's tests drive Chromium through tools/viewer's playwright-core.
  target_compile_definitions(test_pictures_html PRIVATE VANTAGE_HAS_VIEWER=1)
endif()
vantage_add_test(test_tutorial)
add_dependencies(test_tutorial stepped-probe)

# The installed package: the tutorial's plugin built against it out of the tree, and used by the
# installed program (tests/package/out-of-tree).
# The C++ planning example: three features on a plate, planned from the four listed directions:
# -x passes over the plate, under it and away from the wall (+x would hit the wall). (One
# expression: a list of them passes when any one matches.)
add_test(NAME Examples.PlanInCppPlansThePlateFromCode COMMAND plan-in-cpp)
set_tests_properties(Examples.PlanInCppPlansThePlateFromCode PROPERTIES
  PASS_REGULAR_EXPRESSION "3 of 3 features accessible, 1 setup\\(s\\), optimal\nsetup 0: direction \\(-1, 0, 0\\): top .* under .* by_the_wall ")
add_test(NAME Package.ThePluginTutorialBuildsAgainstTheInstalledPackage
  COMMAND ${PROJECT_SOURCE_DIR}/tests/package/out-of-tree ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/out-of-tree ${CMAKE_CXX_COMPILER} ${VANTAGE_CCACHE_PROGRAM})
set_tests_properties(Package.ThePluginTutorialBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 900)
# The Debian package (CPack): what it holds, its dependencies, and the unpacked program and module.
if(TARGET vantage_python)
  add_test(NAME Package.TheDebianPackageHoldsTheProgramPluginsAndModule
    COMMAND ${PROJECT_SOURCE_DIR}/tests/package/debian ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/debian)
  # Not beside the other package test: both install the build (into their own folders).
  set_tests_properties(Package.TheDebianPackageHoldsTheProgramPluginsAndModule PROPERTIES TIMEOUT 900
    RUN_SERIAL TRUE)
endif()

# The Python module (docs/python.md): its pytest suite, the README's import, and the example that
# compares two backends and plots a cone. Not in the sanitizer build (no module there).
if(TARGET vantage_python)
  set(_pyenv "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "VANTAGE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "MPLBACKEND=Agg")
  add_test(NAME Python.Module COMMAND ${VANTAGE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  add_test(NAME Python.ImportsAsTheReadmeSays
    COMMAND ${VANTAGE_PYTHON_EXECUTABLE} -c "import vantage; print(sorted(p['name'] for p in vantage.plugins() if p['state'] == 'loaded'))")
  add_test(NAME Python.CompareBackendsExample
    COMMAND ${VANTAGE_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/docs/examples/compare_backends.py --out ${CMAKE_CURRENT_BINARY_DIR}/compare_backends.png)
  set_tests_properties(Python.Module Python.ImportsAsTheReadmeSays Python.CompareBackendsExample PROPERTIES ENVIRONMENT "${_pyenv}" TIMEOUT 900)
  set_tests_properties(Python.ImportsAsTheReadmeSays PROPERTIES PASS_REGULAR_EXPRESSION "'raster'.*'straight'")
  set_tests_properties(Python.CompareBackendsExample PROPERTIES
    PASS_REGULAR_EXPRESSION "raster: 3 setups \\(optimal\\), 4 of 5 features accessible.*wrote [^\n]*compare_backends.png")
endif()
