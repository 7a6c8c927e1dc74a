find_package(PNG REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(vantage_app STATIC vantage/Job.cpp vantage/SceneConfig.cpp vantage/Inspection.cpp vantage/Calibration.cpp vantage/Output.cpp vantage/OutputFolder.cpp
  vantage/Faces.cpp vantage/Bench.cpp vantage/BenchApproach.cpp vantage/LimitsConfig.cpp vantage/Exports.cpp
  vantage/Pictures.cpp vantage/Html.cpp vantage/StageStop.cpp)
# Linked into the Python module too: position-independent.
set_target_properties(vantage_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(vantage_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vantage)
target_link_libraries(vantage_app PUBLIC vantage_framework vantage_planning PRIVATE PNG::PNG PkgConfig::OSMESA vantage_warnings)

add_executable(vantage vantage/main.cpp)
target_link_libraries(vantage PRIVATE vantage_app vantage_warnings)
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
