# Geometry tests, mirroring rt_mesh's parts.
rtmesh_test(triangulation_test core/triangulation_test.cpp)
rtmesh_test(disk_mesh_test core/disk_mesh_test.cpp)
rtmesh_test(topcom_test core/topcom_test.cpp)
rtmesh_test(asset_test asset/asset_test.cpp)
rtmesh_test(lod_test runtime/lod_test.cpp)
rtmesh_test(bake_test bake/bake_test.cpp)
rtmesh_test(bake_asset_test bake/bake_asset_test.cpp)
rtmesh_test(morph_test bake/morph_test.cpp)
