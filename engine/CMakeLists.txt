# engine: the Vulkan renderer (filled in by the engine issue).
add_library(rtmesh_engine INTERFACE)
add_library(rtmesh::engine ALIAS rtmesh_engine)
target_link_libraries(rtmesh_engine INTERFACE rtmesh::rt_mesh)
