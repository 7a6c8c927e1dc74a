add_library(vantage_framework SHARED
  src/BentProbe.cpp
  src/Core.cpp
  src/Config.cpp
  src/CubeMap.cpp
  src/Dilation.cpp
  src/FaceBound.cpp
  src/Feature.cpp
  src/Files.cpp
  src/Guard.cpp
  src/Memory.cpp
  src/Mesh.cpp
  src/MeshGeometry.cpp
  src/MeshLoader.cpp
  src/ObservationSpace.cpp
  src/Parallel.cpp
  src/Parameters.cpp
  src/PluginHost.cpp
  src/Primitives.cpp
  src/ProbeCheck.cpp
  src/SetCover.cpp
  src/Solid.cpp
  src/TriangleTree.cpp
  src/Visibility.cpp
)
add_library(Vantage::framework ALIAS vantage_framework)
# SOVERSION 0 while the project is 0.x; the plugin ABI (kAbiVersion) is checked at load besides.
set_target_properties(vantage_framework PROPERTIES OUTPUT_NAME vantage EXPORT_NAME framework VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(vantage_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(vantage_framework
  PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json Boost::headers
  PRIVATE Boost::filesystem Threads::Threads ${CMAKE_DL_LIBS} vantage_warnings)
target_compile_definitions(vantage_framework PUBLIC VANTAGE_VERSION="${PROJECT_VERSION}")
if(VANTAGE_SANITIZE)
  # A program linked against a sanitized build (in the tree or through its installed package)
  # needs the sanitizers' runtime the libraries call into.
  target_link_options(vantage_framework INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS vantage_framework EXPORT VantageTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The planning library (Vantage::planning): typed problems and plans, one function per step.
add_subdirectory(planning)
