find_package(CGAL REQUIRED)
# Two CGAL-heavy files (~20 s and ~1 GB each to compile): the cones and the backend.
vantage_add_plugin(exact-cgal SOURCES SphericalPolygon.cpp ExactCgal.cpp LIBS CGAL::CGAL)
