# libvantage_planning: the inspection and calibration planners as a library (docs/planning.md).
# The command-line tool, the Python module and user programs sit on it. Programs built against it
# need only the framework's dependencies; building it needs CGAL too (the exact image gaps of the
# calibration planner, a private dependency of the shared library).
add_library(vantage_planning SHARED
  src/ApproachCheck.cpp
  src/BentSetups.cpp
  src/Calibration.cpp
  src/Candidates.cpp
  src/Clearance.cpp
  src/Distribution.cpp
  src/Geometry.cpp
  src/ImageGaps.cpp
  src/Inspection.cpp
  src/Limits.cpp
  src/Network.cpp
  src/Sequence.cpp
  src/Setups.cpp
  src/Uncertainty.cpp
)
add_library(Vantage::planning ALIAS vantage_planning)
set_target_properties(vantage_planning PROPERTIES EXPORT_NAME planning VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(vantage_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
find_package(CGAL REQUIRED)
target_link_libraries(vantage_planning PUBLIC vantage_framework PRIVATE Threads::Threads CGAL::CGAL vantage_warnings)
# CGAL's arrangements (under its Boolean set operations) downcast DCEL records, which UBSan's vptr
# check reports (as for the exact-cgal plugin): third-party, so that check is off for this file.
if(VANTAGE_SANITIZE)
  set_source_files_properties(src/ImageGaps.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
install(TARGETS vantage_planning EXPORT VantageTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
