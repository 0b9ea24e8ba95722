# clshade-bench: Google Benchmark suite (bench/*.cpp). Files whose speed is the point get their
# own flags: the OpenMP peer is what a user would build (-O3 -march=native -ffast-math), the FMA
# peak loop needs the host's widest vectors.
file(GLOB CLSHADE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(CLSHADE_BENCH_SOURCES)
  find_package(benchmark REQUIRED)
  add_executable(clshade-bench ${CLSHADE_BENCH_SOURCES})
  target_link_libraries(clshade-bench PRIVATE clshade_core benchmark::benchmark embree
                        OpenMP::OpenMP_CXX)
  target_compile_options(clshade-bench PRIVATE ${CLSHADE_WARNINGS})
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/peer_omp.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/peer_omp_tiled.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/peer_omp_area.cpp PROPERTIES
                              COMPILE_OPTIONS "-O3;-march=native;-ffast-math;-ffp-contract=fast")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/peak_fma.cpp PROPERTIES COMPILE_OPTIONS
                              "-O3;-march=native")
  set_target_properties(clshade-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
# The raster cases' tessellated spheres come from the test meshes (no GoogleTest needed).
if(TARGET clshade-bench)
  target_sources(clshade-bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/support/meshes.cpp)
  target_compile_definitions(clshade-bench PRIVATE CLSHADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
