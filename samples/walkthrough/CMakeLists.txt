# walkthrough: a scene of baked assets along a camera path (LOD by distance,
# morphing), headless PNGs + timing summary, or a GLFW window when a display exists.
add_executable(walkthrough main.cpp)
target_link_libraries(walkthrough PRIVATE rtmesh::engine rtmesh::rt_mesh nlohmann_json::nlohmann_json rtmesh_warnings)

# The assets of scene.json, baked with this build's rtmesh (not part of ALL):
#   ninja walkthrough_assets && bin/walkthrough --scene ../samples/walkthrough/scene.json \
#       --asset-dir samples/walkthrough/assets
set(WALKTHROUGH_MESHES "${PROJECT_SOURCE_DIR}/tests/data/meshes")
set(WALKTHROUGH_ASSETS "${CMAKE_CURRENT_BINARY_DIR}/assets")
if(TARGET rtmesh)
  add_custom_command(
    OUTPUT ${WALKTHROUGH_ASSETS}/spot.gltf ${WALKTHROUGH_ASSETS}/bunny.gltf ${WALKTHROUGH_ASSETS}/spot_bunny.glb
    COMMAND ${CMAKE_COMMAND} -E make_directory ${WALKTHROUGH_ASSETS}
    COMMAND $<TARGET_FILE:rtmesh> bake ${PROJECT_SOURCE_DIR}/samples/data/spot.obj -o ${WALKTHROUGH_ASSETS}/spot.gltf --force
    COMMAND $<TARGET_FILE:rtmesh> bake ${WALKTHROUGH_MESHES}/bunny.obj -o ${WALKTHROUGH_ASSETS}/bunny.gltf --force
    COMMAND $<TARGET_FILE:rtmesh> morph-bake ${WALKTHROUGH_MESHES}/spot.obj ${WALKTHROUGH_MESHES}/bunny.obj
            --pairs ${PROJECT_SOURCE_DIR}/tests/data/morph/spot_bunny.pairs.json -o ${WALKTHROUGH_ASSETS}/spot_bunny.glb --force
    DEPENDS rtmesh
    COMMENT "walkthrough: baking spot, bunny and the spot -> bunny morph"
    VERBATIM)
  add_custom_target(walkthrough_assets DEPENDS
    ${WALKTHROUGH_ASSETS}/spot.gltf ${WALKTHROUGH_ASSETS}/bunny.gltf ${WALKTHROUGH_ASSETS}/spot_bunny.glb)
endif()

# The headless smoke test (ctest walkthrough_headless, smoke.sh) is registered in
# tests/engine/CMakeLists.txt: samples/ is configured before testing is enabled.
