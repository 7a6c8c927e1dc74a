# Deliberately broken plugins for the host's tests; they live apart from the real plugins.
set(_dir ${CMAKE_CURRENT_BINARY_DIR})
function(bad_plugin name source)
  add_library(bad_${name} MODULE ${source})
  target_link_libraries(bad_${name} PRIVATE vantage_framework)
  set_target_properties(bad_${name} PROPERTIES PREFIX "" OUTPUT_NAME "vantage_plugin_${name}"
    LIBRARY_OUTPUT_DIRECTORY ${_dir} CXX_VISIBILITY_PRESET hidden)
  target_compile_definitions(bad_${name} PRIVATE ${ARGN})
  set_property(GLOBAL APPEND PROPERTY VANTAGE_BAD_PLUGINS bad_${name})
endfunction()
bad_plugin(abi-mismatch abi_mismatch.cpp)
bad_plugin(not-a-plugin not_a_plugin.cpp)
bad_plugin(interface-mismatch misc.cpp VARIANT=1)
bad_plugin(throwing misc.cpp VARIANT=2)
bad_plugin(duplicate misc.cpp VARIANT=3)
bad_plugin(unknown-kind misc.cpp VARIANT=4)
bad_plugin(manifest-throws misc.cpp VARIANT=5)
# Built with other flags than the host: -mavx's Eigen alignment, the pre-C++11 std::string.
bad_plugin(eigen-aligned misc.cpp VARIANT=6 EIGEN_MAX_STATIC_ALIGN_BYTES=32)
bad_plugin(old-strings misc.cpp VARIANT=6 _GLIBCXX_USE_CXX11_ABI=0)
# The right ABI integer and a manifest, but no build record.
bad_plugin(no-build-record no_build_record.cpp)
# Not a shared library at all.
file(WRITE ${_dir}/vantage_plugin_garbage.so "this is not an ELF file\n")
bad_plugin(faulty faulty.cpp)
# Well-formed and wrong: the conformance kit must fail each of its plugins.
bad_plugin(wrong wrong.cpp)
# Code that runs on load, in a folder of its own: the trust tests point plugin_path at it.
add_library(bad_constructor MODULE constructor.cpp)
set_target_properties(bad_constructor PROPERTIES PREFIX "" OUTPUT_NAME "vantage_plugin_constructor"
  LIBRARY_OUTPUT_DIRECTORY ${_dir}/../constructor-plugin)
set_property(GLOBAL APPEND PROPERTY VANTAGE_BAD_PLUGINS bad_constructor)
