add_subdirectory(rtmesh)
add_subdirectory(lod_strip)
