rtmesh_test(triangulation_test triangulation_test.cpp)
rtmesh_test(disk_mesh_test disk_mesh_test.cpp)
rtmesh_test(topcom_test topcom_test.cpp)
rtmesh_test(bake_test bake_test.cpp)
