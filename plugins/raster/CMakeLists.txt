# raster: Raster.cpp (the backend and its sampling policies), Hierarchy.cpp (the bounding-box
# hierarchy), Bits.h (the bitmap of row spans), Clip.h (clipping and scan conversion).
vantage_add_plugin(raster SOURCES Raster.cpp Hierarchy.cpp)
set_source_files_properties(Raster.cpp Hierarchy.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
