# morph_strip: the morph sequences in docs/ (paper Figure 8) and the demo's contact sheet.
add_executable(morph_strip main.cpp)
target_link_libraries(morph_strip PRIVATE rtmesh::engine rtmesh::rt_mesh rtmesh_sample_common rtmesh_warnings)
