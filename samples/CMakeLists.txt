# What the tools share (samples/common): argument parsing, one-line errors,
# value parsers; and the offscreen helpers of the picture tools.
add_library(rtmesh_sample_common STATIC common/cli.cpp common/offscreen.cpp)
target_include_directories(rtmesh_sample_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(rtmesh_sample_common PUBLIC nlohmann_json::nlohmann_json rtmesh::engine PRIVATE rtmesh_warnings)
add_subdirectory(rtmesh)
add_subdirectory(lod_strip)
add_subdirectory(morph_strip)
add_subdirectory(walkthrough)
add_subdirectory(embed)
