find_package(CGAL REQUIRED)
# Two CGAL-heavy files (~20 s and ~1 GB each to compile): the cones and the backend.
vantage_add_plugin(exact-cgal SOURCES SphericalPolygon.cpp ExactCgal.cpp Dilate.cpp LIBS CGAL::CGAL)
# CGAL's arrangement iterators downcast DCEL records (Arrangement_2_iterators.h), which UBSan's
# vptr check reports; third-party, so that one check is off for this plugin in sanitizer builds.
if(VANTAGE_SANITIZE)
  target_compile_options(exact-cgal PRIVATE -fno-sanitize=vptr)
endif()
