# vantage_add_plugin(<name> SOURCES <file>... [LIBS <target>...]
#                    [OUTPUT_DIRECTORY <dir>] [INSTALL_DESTINATION <dir>])
#
# A Vantage plugin library: a MODULE named vantage_plugin_<name>.so, linked with
# Vantage::framework, C++20, its symbols hidden but for the three that VANTAGE_PLUGIN_LIBRARY
# exports (vantage/PluginLibrary.h). OUTPUT_DIRECTORY is where the build puts it (default: the
# variable VANTAGE_PLUGIN_OUTPUT_DIRECTORY, else CMake's default); INSTALL_DESTINATION, when
# given (default: VANTAGE_PLUGIN_INSTALL_DESTINATION), installs it there. The host loads it from
# a trusted folder: `vantage plugins --plugin-path <dir>` shows whether it loaded and why not
# (docs/plugins.md). Used by the project's own plugins and, from the installed package
# (find_package(Vantage)), by plugins built out of the tree.
function(vantage_add_plugin name)
  cmake_parse_arguments(P "" "OUTPUT_DIRECTORY;INSTALL_DESTINATION" "SOURCES;LIBS" ${ARGN})
  if(P_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "vantage_add_plugin(${name}): unknown arguments ${P_UNPARSED_ARGUMENTS} (expected SOURCES, LIBS, OUTPUT_DIRECTORY, INSTALL_DESTINATION)")
  endif()
  if(NOT P_SOURCES)
    message(FATAL_ERROR "vantage_add_plugin(${name}): no SOURCES")
  endif()
  if(NOT DEFINED P_OUTPUT_DIRECTORY AND DEFINED VANTAGE_PLUGIN_OUTPUT_DIRECTORY)
    set(P_OUTPUT_DIRECTORY ${VANTAGE_PLUGIN_OUTPUT_DIRECTORY})
  endif()
  if(NOT DEFINED P_INSTALL_DESTINATION AND DEFINED VANTAGE_PLUGIN_INSTALL_DESTINATION)
    set(P_INSTALL_DESTINATION ${VANTAGE_PLUGIN_INSTALL_DESTINATION})
  endif()
  add_library(${name} MODULE ${P_SOURCES})
  target_link_libraries(${name} PRIVATE Vantage::framework ${VANTAGE_PLUGIN_EXTRA_LIBS} ${P_LIBS})
  target_compile_features(${name} PRIVATE cxx_std_20)
  set_target_properties(${name} PROPERTIES
    PREFIX "" SUFFIX ".so" OUTPUT_NAME "vantage_plugin_${name}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(P_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${P_OUTPUT_DIRECTORY})
  endif()
  if(P_INSTALL_DESTINATION)
    install(TARGETS ${name} LIBRARY DESTINATION ${P_INSTALL_DESTINATION})
  endif()
  set_property(GLOBAL APPEND PROPERTY VANTAGE_PLUGINS ${name})
endfunction()
