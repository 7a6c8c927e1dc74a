vantage_add_plugin(dmis SOURCES Dmis.cpp)
