find_package(benchmark REQUIRED)
add_executable(bench_accessibility bench_accessibility.cpp)
target_link_libraries(bench_accessibility PRIVATE vantage_framework benchmark::benchmark vantage_warnings)
target_compile_definitions(bench_accessibility PRIVATE VANTAGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_include_directories(bench_accessibility PRIVATE ${PROJECT_SOURCE_DIR}/tests)
get_property(_plugins GLOBAL PROPERTY VANTAGE_PLUGINS)
add_dependencies(bench_accessibility ${_plugins})

add_executable(bench_visibility bench_visibility.cpp)
target_link_libraries(bench_visibility PRIVATE vantage_framework vantage_app vantage_warnings)
target_include_directories(bench_visibility PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(bench_visibility PRIVATE VANTAGE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_visibility ${_plugins})
