vantage_add_plugin(bent SOURCES BentProbes.cpp)
