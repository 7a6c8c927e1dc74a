# Planning from C++ with the planning library (docs/planning.md): a program of its own, built with
# Vantage, or on its own against an installed Vantage,
#   cmake -S docs/examples/plan-in-cpp -B build-plan -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-plan && build-plan/plan-in-cpp
cmake_minimum_required(VERSION 3.20)
project(plan-in-cpp LANGUAGES CXX)
if(NOT TARGET Vantage::planning)
  find_package(Vantage 0.1 REQUIRED)
  set(_plugins ${Vantage_PLUGIN_DIR})
else()
  set(_plugins ${VANTAGE_PLUGIN_OUTPUT_DIRECTORY})
endif()
add_executable(plan-in-cpp plan.cpp)
target_compile_features(plan-in-cpp PRIVATE cxx_std_20)
target_link_libraries(plan-in-cpp PRIVATE Vantage::planning)
# The program finds the plugins where Vantage put them; a user's own would come from a folder they trust.
target_compile_definitions(plan-in-cpp PRIVATE PLUGIN_DIR="${_plugins}")
