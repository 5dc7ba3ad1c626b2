add_subdirectory(rtmesh)
