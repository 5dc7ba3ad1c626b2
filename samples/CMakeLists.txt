add_subdirectory(rtmesh)
add_subdirectory(lod_strip)
add_subdirectory(morph_strip)
