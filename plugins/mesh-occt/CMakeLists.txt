# OpenCASCADE (Debian's libocct-*-dev); its config wants the modules it was built with,
# Visualization among them.
find_package(OpenCASCADE REQUIRED COMPONENTS FoundationClasses ModelingData ModelingAlgorithms Visualization
  ApplicationFramework DataExchange)
vantage_add_plugin(mesh-occt SOURCES OcctLoader.cpp
  LIBS TKernel TKMath TKG3d TKBRep TKGeomBase TKTopAlgo TKMesh TKLCAF TKXCAF TKXSBase TKSTEP TKSTEPBase TKIGES TKXDESTEP TKXDEIGES)
# OCCT's headers are not warning-clean: they are system headers to us.
target_include_directories(mesh-occt SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
