# The tutorial's probe plugin (docs/probe-plugin-tutorial.md). Built with the project into its own
# folder, as a plugin of yours would be: a config finds it through `plugin_path`.
add_library(stepped-probe MODULE SteppedProbe.cpp)
target_link_libraries(stepped-probe PRIVATE vantage_framework vantage_warnings)
set_target_properties(stepped-probe PROPERTIES PREFIX "" OUTPUT_NAME "vantage_plugin_stepped-probe"
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tutorial-plugins CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
