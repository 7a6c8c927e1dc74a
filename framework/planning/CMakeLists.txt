# libvantage_planning: the inspection planner as a library (docs/planning.md). It needs only the
# framework's dependencies; the command-line tool, the Python module and user programs sit on it.
add_library(vantage_planning SHARED
  src/ApproachCheck.cpp
  src/BentSetups.cpp
  src/Candidates.cpp
  src/Inspection.cpp
  src/Limits.cpp
)
add_library(Vantage::planning ALIAS vantage_planning)
set_target_properties(vantage_planning PROPERTIES EXPORT_NAME planning VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(vantage_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(vantage_planning PUBLIC vantage_framework PRIVATE Threads::Threads vantage_warnings)
install(TARGETS vantage_planning EXPORT VantageTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
