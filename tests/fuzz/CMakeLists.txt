# libFuzzer targets for every parser of user input (VANTAGE_FUZZ=ON, clang): the mesh loader
# per format, the YAML configuration, each cone representation's decoder. tests/fuzz/run runs
# them for a bounded time each from the seed corpus; docs/robustness.md says how.
get_property(_plugins GLOBAL PROPERTY VANTAGE_PLUGINS)
function(vantage_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE vantage_framework vantage_app vantage_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE ${ARGN})
  add_dependencies(${name} ${_plugins})
endfunction()

foreach(ext stl obj ply off)
  vantage_add_fuzzer(fuzz_mesh_${ext} fuzz_mesh.cpp VANTAGE_FUZZ_EXTENSION="${ext}" VANTAGE_FUZZ_LOADER="mesh-assimp")
endforeach()
foreach(ext step igs)
  vantage_add_fuzzer(fuzz_mesh_${ext} fuzz_mesh.cpp VANTAGE_FUZZ_EXTENSION="${ext}" VANTAGE_FUZZ_LOADER="mesh-occt")
endforeach()
vantage_add_fuzzer(fuzz_cone_cubemap fuzz_cone.cpp VANTAGE_FUZZ_CONE="cubemap")
vantage_add_fuzzer(fuzz_cone_spherical_polygon fuzz_cone.cpp VANTAGE_FUZZ_CONE="spherical-polygon")
vantage_add_fuzzer(fuzz_config fuzz_config.cpp VANTAGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
