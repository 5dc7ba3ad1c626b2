# walkthrough: a scene of baked assets along a camera path (LOD by distance,
# morphing), headless PNGs + timing summary, or a GLFW window when a display exists.
add_executable(walkthrough main.cpp options.cpp scene.cpp camera.cpp fly_camera.cpp placement.cpp stats.cpp
                           lod_scene.cpp)
target_link_libraries(walkthrough PRIVATE rtmesh::engine rtmesh::rt_mesh nlohmann_json::nlohmann_json rtmesh_warnings)
# --lod-mode chain draws a meshopt LOD chain (issue 27): meshoptimizer (MIT,
# the benchmarks' quality baseline) when it is installed; without it that
# mode says so.
find_package(meshoptimizer QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  target_link_libraries(walkthrough PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(walkthrough PRIVATE RTMESH_WALKTHROUGH_MESHOPT=1)
else()
  target_compile_definitions(walkthrough PRIVATE RTMESH_WALKTHROUGH_MESHOPT=0)
endif()

# The assets of scene.json, baked with this build's rtmesh (not part of ALL):
#   ninja walkthrough_assets && bin/walkthrough --scene ../samples/walkthrough/scene.json \
#       --asset-dir samples/walkthrough/assets
set(WALKTHROUGH_MESHES "${PROJECT_SOURCE_DIR}/tests/data/meshes")
set(WALKTHROUGH_ASSETS "${CMAKE_CURRENT_BINARY_DIR}/assets")
if(TARGET rtmesh)
  set(_wa ${WALKTHROUGH_ASSETS})
  set(_wa_outputs ${_wa}/spot.gltf ${_wa}/bunny.gltf ${_wa}/spot_bunny.glb ${_wa}/mountain.gltf ${_wa}/fox.glb
                  ${_wa}/truck.glb ${_wa}/lamp.gltf ${_wa}/torusknot.gltf)
  add_custom_command(
    OUTPUT ${_wa_outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_wa}
    COMMAND $<TARGET_FILE:rtmesh> bake ${PROJECT_SOURCE_DIR}/samples/data/spot.obj -o ${_wa}/spot.gltf --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/bunny.obj -o ${_wa}/bunny.gltf --force
    COMMAND $<TARGET_FILE:rtmesh> morph-bake ${WALKTHROUGH_MESHES}/spot.obj ${WALKTHROUGH_MESHES}/bunny.obj
            --pairs ${PROJECT_SOURCE_DIR}/tests/data/morph/spot_bunny.pairs.json -o ${_wa}/spot_bunny.glb --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/mountain.obj -o ${_wa}/mountain.gltf --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/Fox.glb -o ${_wa}/fox.glb --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/CesiumMilkTruck.glb -o ${_wa}/truck.glb --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/AnisotropyBarnLamp/AnisotropyBarnLamp.gltf
            -o ${_wa}/lamp.gltf --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/torusknot.gltf -o ${_wa}/torusknot.gltf --force
    DEPENDS rtmesh
    COMMENT "walkthrough: baking the scene's assets (mountain ground, Fox, truck, lamp, torus knot, spot, bunny, morph)"
    VERBATIM)
  add_custom_target(walkthrough_assets DEPENDS ${_wa_outputs})
endif()

# The headless smoke test (ctest walkthrough_headless, smoke.sh) is registered in
# tests/engine/CMakeLists.txt: samples/ is configured before testing is enabled.
