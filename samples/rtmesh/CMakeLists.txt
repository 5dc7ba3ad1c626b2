# The rtmesh command-line tool (docs/DESIGN.md "Command line").
# RTMESH_CLI_CGAL_BASELINE: `rtmesh bench` times CGAL's Regular_triangulation_2
# beside rtmesh's own kernel (the issue's baseline). CGAL's triangulations are
# GPL-3.0-or-later, so with it ON the CLI binary carries GPL code; OFF builds
# a CLI without CGAL (bench then reports no baseline). README "License situation".
option(RTMESH_CLI_CGAL_BASELINE "rtmesh bench measures a CGAL baseline (links GPL-3 CGAL into the CLI)" ON)
add_executable(rtmesh main.cpp cmd_regularize.cpp cmd_bake.cpp cmd_lod.cpp cmd_bench.cpp cmd_render.cpp cmd_morph.cpp)
target_link_libraries(rtmesh PRIVATE rtmesh::rt_mesh rtmesh::engine rtmesh_sample_common rtmesh_warnings)
if(RTMESH_CLI_CGAL_BASELINE)
  target_link_libraries(rtmesh PRIVATE rtmesh::cgal)
  target_compile_definitions(rtmesh PRIVATE RTMESH_CGAL_BASELINE)
endif()
