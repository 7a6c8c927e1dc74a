# The tutorial's probe plugin (docs/probe-plugin-tutorial.md), as a project of its own: built with
# Vantage into its own folder, or on its own against an installed Vantage,
#   cmake -S docs/tutorial/stepped-probe -B build-stepped -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-stepped
# into build-stepped/tutorial-plugins/. A config finds it through `plugin_path`.
cmake_minimum_required(VERSION 3.20)
project(stepped-probe LANGUAGES CXX)
if(NOT TARGET Vantage::framework)
  find_package(Vantage 0.1 REQUIRED)
endif()
vantage_add_plugin(stepped-probe SOURCES SteppedProbe.cpp OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tutorial-plugins)
