# CGAL adapter for tingrow-bench: built by bench/run.sh into bench/cgal/build (never by cargo).
cmake_minimum_required(VERSION 3.16)
project(tingrow_bench_cgal CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(CGAL REQUIRED)
add_executable(cgal-adapter cgal_adapter.cpp)
target_link_libraries(cgal-adapter PRIVATE CGAL::CGAL)
target_compile_features(cgal-adapter PRIVATE cxx_std_17)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
target_compile_definitions(cgal-adapter PRIVATE
  "CGAL_BENCH_FLAGS=\"CMake ${CMAKE_BUILD_TYPE} build (${CMAKE_CXX_FLAGS_${_bt}}, plus the CGAL::CGAL target flags: -frounding-math)\"")
# The constrained-Delaunay adapter of `tingrow-bench cdt` (bench/cdt.sh), built the same way.
add_executable(cgal-cdt-adapter cgal_cdt_adapter.cpp)
target_link_libraries(cgal-cdt-adapter PRIVATE CGAL::CGAL)
target_compile_features(cgal-cdt-adapter PRIVATE cxx_std_17)
target_compile_definitions(cgal-cdt-adapter PRIVATE
  "CGAL_BENCH_FLAGS=\"CMake ${CMAKE_BUILD_TYPE} build (${CMAKE_CXX_FLAGS_${_bt}}, plus the CGAL::CGAL target flags: -frounding-math)\"")
