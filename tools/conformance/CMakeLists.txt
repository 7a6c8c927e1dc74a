# vantage-conformance, the conformance kit (docs/plugins.md, "Conformance"): the suites every
# plugin of a kind must pass, run on one plugin file. Installed beside `vantage`; it finds the
# installed plugins (the references some suites use) as `vantage` does.
find_package(GTest REQUIRED)
add_executable(vantage-conformance main.cpp Kit.cpp AccessibilityConformance.cpp ApproachConformance.cpp ConeConformance.cpp
  ExportConformance.cpp MeshConformance.cpp ProbeConformance.cpp SetCoverConformance.cpp VisibilityConformance.cpp)
# The independent references are the tests' (tests/support): headers only.
target_include_directories(vantage-conformance PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vantage-conformance PRIVATE vantage_framework GTest::gtest vantage_warnings)
get_property(_plugins GLOBAL PROPERTY VANTAGE_PLUGINS)
add_dependencies(vantage-conformance ${_plugins})
install(TARGETS vantage-conformance RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
