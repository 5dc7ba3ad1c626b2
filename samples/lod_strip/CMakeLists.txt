# lod_strip: the LOD strips in docs/ (paper Figure 9), rendered offscreen.
add_executable(lod_strip main.cpp)
target_link_libraries(lod_strip PRIVATE rtmesh::engine rtmesh::rt_mesh rtmesh_sample_common rtmesh_warnings)
# --meshopt compares with meshopt_simplify (the quality baseline) when meshoptimizer is found.
find_package(meshoptimizer QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  target_link_libraries(lod_strip PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(lod_strip PRIVATE RTMESH_HAVE_MESHOPTIMIZER)
endif()
