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
option(VANTAGE_BUILD_TOOLS "Build the vantage command-line tool" ON)
# The Python module (pybind11): not in the sanitizer build, whose runtime a plain python3
# would have to preload.
option(VANTAGE_WITH_PYTHON "Build the Python module (tools/python, docs/python.md)" ON)
option(VANTAGE_WITH_ALL_PLUGINS "Default of every VANTAGE_WITH_<PLUGIN> option (plugins/CMakeLists.txt)" ON)
option(VANTAGE_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(VANTAGE_WERROR "Treat warnings as errors" OFF)
option(VANTAGE_VIEWER "Build the 3-D viewer into report.html (tools/viewer: Node.js, npm ci)" ON)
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
include(GNUInstallDirs)
set(VANTAGE_INSTALL_PLUGIN_DIR lib/vantage/plugins)  # the host looks in ../lib/vantage/plugins from bin/
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(cmake/VantagePlugin.cmake)
set(VANTAGE_PLUGIN_OUTPUT_DIRECTORY ${VANTAGE_PLUGIN_OUTPUT_DIR})
set(VANTAGE_PLUGIN_INSTALL_DESTINATION ${VANTAGE_INSTALL_PLUGIN_DIR})
set(VANTAGE_PLUGIN_EXTRA_LIBS vantage_warnings)

add_subdirectory(framework)
add_subdirectory(plugins)
if(VANTAGE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

# The package: find_package(Vantage) from the install prefix (docs/plugins.md, "Out of the tree").
include(CMakePackageConfigHelpers)
set(VANTAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Vantage)
install(EXPORT VantageTargets NAMESPACE Vantage:: DESTINATION ${VANTAGE_CMAKE_DIR})
configure_package_config_file(cmake/VantageConfig.cmake.in ${CMAKE_BINARY_DIR}/VantageConfig.cmake
  INSTALL_DESTINATION ${VANTAGE_CMAKE_DIR} PATH_VARS VANTAGE_INSTALL_PLUGIN_DIR CMAKE_INSTALL_BINDIR)
# 0.x: a minor release may change the plugin ABI.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/VantageConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/VantageConfig.cmake ${CMAKE_BINARY_DIR}/VantageConfigVersion.cmake
  cmake/VantagePlugin.cmake DESTINATION ${VANTAGE_CMAKE_DIR})

if(VANTAGE_BUILD_TESTS)
  if(NOT VANTAGE_BUILD_TOOLS OR VANTAGE_PLUGINS_LEFT_OUT)
    message(FATAL_ERROR "the test suite needs the tools and every plugin (left out: ${VANTAGE_PLUGINS_LEFT_OUT}); "
      "configure a smaller build with -DVANTAGE_BUILD_TESTS=OFF -DVANTAGE_BUILD_BENCHMARKS=OFF")
  endif()
  enable_testing()
  # The probe-plugin tutorial's example, built and tested like a user's plugin; not installed.
  set(VANTAGE_PLUGIN_INSTALL_DESTINATION "")
  add_subdirectory(docs/tutorial/stepped-probe)
  # The C++ planning example (docs/planning.md), built and run like a user's program.
  add_subdirectory(docs/examples/plan-in-cpp)
  target_link_libraries(plan-in-cpp PRIVATE vantage_warnings)
  add_dependencies(plan-in-cpp raster straight cubemap set-cover)
  add_subdirectory(tests)
endif()
if(VANTAGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(VANTAGE_BUILD_BENCHMARKS)
  if(NOT VANTAGE_BUILD_TOOLS OR VANTAGE_PLUGINS_LEFT_OUT)
    message(FATAL_ERROR "the benchmarks need the tools and every plugin (left out: ${VANTAGE_PLUGINS_LEFT_OUT}); "
      "configure with -DVANTAGE_BUILD_BENCHMARKS=OFF")
  endif()
  add_subdirectory(benchmarks)
endif()

# A Debian package of the install (docs/plugins.md, "Out of the tree"):
#   cmake --build build --target package    (or: cd build && cpack -G DEB)
# gives vantage_<version>_<arch>.deb, installing to /usr; its dependencies are the Debian
# libraries the binaries link (dpkg-shlibdeps) and the Python module's.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vantage)
set(CPACK_PACKAGE_VENDOR "the Vantage authors")
set(CPACK_PACKAGE_CONTACT "Vantage maintainers <vantage@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "accessibility and visibility planning for dimensional metrology")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The plugins and the Python module are found by dpkg-shlibdeps too, but link libvantage itself.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_BINARY_DIR}/lib)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy, python3-yaml")
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_STRIP_FILES ON)
include(CPack)
