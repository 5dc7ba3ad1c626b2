# The rtmesh command-line tool (docs/DESIGN.md "Command line").
add_executable(rtmesh main.cpp cmd_regularize.cpp cmd_bake.cpp cmd_lod.cpp cmd_bench.cpp cmd_render.cpp cmd_morph.cpp)
target_link_libraries(rtmesh PRIVATE rtmesh::rt_mesh rtmesh::cgal rtmesh::engine rtmesh_sample_common rtmesh_warnings)
