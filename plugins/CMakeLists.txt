# Each plugin can be left out (-DVANTAGE_WITH_EXACT_CGAL=OFF, or -DVANTAGE_WITH_ALL_PLUGINS=OFF
# and the ones wanted ON), so a build needs only the dependencies of the plugins it makes: the
# framework itself needs Eigen, Boost, yaml-cpp and nlohmann-json.
set(_plugins cubemap discrete-gl mesh-assimp mesh-occt straight bent set-cover fcl-rays embree sst raster
  ompl-approach exact-cgal dmis)
set(_left_out)
foreach(p IN LISTS _plugins)
  string(TOUPPER "${p}" P)
  string(REPLACE "-" "_" P "${P}")
  option(VANTAGE_WITH_${P} "Build the ${p} plugin (plugins/${p})" ${VANTAGE_WITH_ALL_PLUGINS})
  if(VANTAGE_WITH_${P})
    add_subdirectory(${p})
  else()
    list(APPEND _left_out ${p})
  endif()
endforeach()
set(VANTAGE_PLUGINS_LEFT_OUT "${_left_out}" PARENT_SCOPE)
