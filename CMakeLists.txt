cmake_minimum_required(VERSION 3.20)
project(Vantage VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(VANTAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VANTAGE_BUILD_TESTS "Build the test suite" ON)
option(VANTAGE_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(VANTAGE_WERROR "Treat warnings as errors" OFF)
option(VANTAGE_FUZZ "Build the libFuzzer targets (clang; implies VANTAGE_SANITIZE)" OFF)
option(VANTAGE_CCACHE "Compile through ccache when it is installed" ON)
# ccache as the compiler launcher. Paths under the source tree are hashed relative to it
# (CCACHE_BASEDIR) and the working folder is left out of the hash (CCACHE_NOHASHDIR), so that a
# second clone of the repository, anywhere, reuses the first one's objects: CI's clean-clone
# builds, plain and sanitizer, then cost little more than linking.
if(VANTAGE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(VANTAGE_CCACHE_PROGRAM ccache)
  if(VANTAGE_CCACHE_PROGRAM)
    set(launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${VANTAGE_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${launcher})
  endif()
endif()
if(VANTAGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VANTAGE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  set(VANTAGE_SANITIZE ON CACHE BOOL "" FORCE)
endif()

# Every binary lands in one tree that mirrors an installation, so that the host finds its
# plugins relative to its own location: bin/vantage -> lib/vantage/plugins/*.so.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(VANTAGE_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/vantage/plugins)
set(CMAKE_BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")

add_library(vantage_warnings INTERFACE)
target_compile_options(vantage_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wformat=2)
if(VANTAGE_WERROR)
  target_compile_options(vantage_warnings INTERFACE -Werror)
endif()
if(VANTAGE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VANTAGE_FUZZ)
  # Coverage for libFuzzer in every library and plugin; only the fuzzers link its driver, so
  # the tests of the same build run as plain sanitizer tests.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenCASCADE (Debian's libocct-*-dev) for mesh-occt and its tests; its config wants the
# modules it was built with, Visualization among them.
find_package(OpenCASCADE REQUIRED COMPONENTS FoundationClasses ModelingData ModelingAlgorithms Visualization
  ApplicationFramework DataExchange)

# Plugins are MODULE libraries named vantage_plugin_<name>.so in the plugin folder.
function(vantage_add_plugin target)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${target} MODULE ${P_SOURCES})
  target_link_libraries(${target} PRIVATE vantage_framework vantage_warnings ${P_LIBS})
  set_target_properties(${target} PROPERTIES
    PREFIX "" OUTPUT_NAME "vantage_plugin_${target}"
    LIBRARY_OUTPUT_DIRECTORY ${VANTAGE_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  set_property(GLOBAL APPEND PROPERTY VANTAGE_PLUGINS ${target})
  install(TARGETS ${target} LIBRARY DESTINATION lib/vantage/plugins)
endfunction()

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(tools)

if(VANTAGE_BUILD_TESTS)
  enable_testing()
  # The probe-plugin tutorial's example, built and tested like a user's plugin.
  add_subdirectory(docs/tutorial/stepped-probe)
  add_subdirectory(tests)
endif()
if(VANTAGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(VANTAGE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
