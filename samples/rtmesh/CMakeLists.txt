# The rtmesh command-line tool (docs/DESIGN.md "Command line").
add_executable(rtmesh main.cpp cli.cpp cmd_regularize.cpp cmd_bake.cpp cmd_lod.cpp cmd_bench.cpp cmd_render.cpp cmd_morph.cpp)
target_link_libraries(rtmesh PRIVATE rtmesh::rt_mesh rtmesh::engine nlohmann_json::nlohmann_json rtmesh_warnings)
