vantage_add_plugin(raster SOURCES Raster.cpp)
set_source_files_properties(Raster.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
