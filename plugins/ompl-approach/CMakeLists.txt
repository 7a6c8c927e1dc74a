find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
vantage_add_plugin(ompl-approach SOURCES OmplApproach.cpp LIBS fcl ${OMPL_LIBRARIES})
# OMPL has no imported target; its headers are system headers to our warnings.
target_include_directories(ompl-approach SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
