# lod_strip: the LOD strips in docs/ (paper Figure 9), rendered offscreen.
add_executable(lod_strip main.cpp)
target_link_libraries(lod_strip PRIVATE rtmesh::engine rtmesh::rt_mesh rtmesh_sample_common rtmesh_warnings)
