find_package(GTest REQUIRED)
find_package(Python3 COMPONENTS Interpreter)
include(GoogleTest)

# The meshes the tests use live in the repository (tests/data/meshes, with
# LICENSES.md and MANIFEST.tsv). RTMESH_EXTRA_MESH_DIR may name a folder of
# more meshes (.obj/.gltf/.glb) that bake_all_meshes also bakes and verifies;
# nothing requires it.
set(RTMESH_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data/meshes" CACHE PATH "the test mesh set")
set(RTMESH_EXTRA_MESH_DIR "" CACHE PATH "extra meshes for bake_all_meshes (optional)")
set(RTMESH_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# rtmesh_test(NAME sources... [LIBS libs...]): one gtest executable, one ctest entry per test case.
function(rtmesh_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE rtmesh::rt_mesh GTest::gtest GTest::gtest_main rtmesh_warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    RTMESH_DATA_DIR="${RTMESH_DATA_DIR}" RTMESH_TEST_DATA_DIR="${RTMESH_TEST_DATA_DIR}"
    RTMESH_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

add_subdirectory(rt_mesh)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/engine/CMakeLists.txt)
  add_subdirectory(engine)
endif()
if(RTMESH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Every test mesh through the CLI: bake, verify from the file, Khronos glTF-Validator.
if(TARGET rtmesh)
set(RTMESH_GLTF_VALIDATOR_DIR "${CMAKE_BINARY_DIR}/gltf-validator" CACHE PATH "npm prefix holding gltf-validator")
add_test(NAME bake_all_meshes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/bake_all.sh $<TARGET_FILE:rtmesh> ${RTMESH_DATA_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/baked ${RTMESH_GLTF_VALIDATOR_DIR} "${RTMESH_EXTRA_MESH_DIR}")
set_tests_properties(bake_all_meshes PROPERTIES TIMEOUT 900)
endif()

# Hardening (issue 8): every bad input of tests/data/bad/CASES.tsv through the CLI: non-zero exit,
# one stderr line naming the file and element, no crash, no output or temp file left behind.
if(TARGET rtmesh)
  if(Python3_Interpreter_FOUND)
    add_test(NAME bad_inputs
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/bad_inputs.py $<TARGET_FILE:rtmesh>
              ${CMAKE_CURRENT_SOURCE_DIR}/data/bad ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs ${PROJECT_SOURCE_DIR}/samples/data)
    set_tests_properties(bad_inputs PROPERTIES TIMEOUT 600)
  endif()
endif()
# Validation switched on the usual way (VK_INSTANCE_LAYERS): the loader's note
# that it added the layer is not a failure, so the validated render exits 0.
if(TARGET rtmesh)
  set(_vkil ${CMAKE_CURRENT_BINARY_DIR}/vk_instance_layers)
  add_test(NAME render_with_vk_instance_layers
    COMMAND sh -c "mkdir -p '${_vkil}' && '$<TARGET_FILE:rtmesh>' bake '${PROJECT_SOURCE_DIR}/samples/data/blub_lowres.obj' -o '${_vkil}/blub.gltf' --force >/dev/null && '$<TARGET_FILE:rtmesh>' render '${_vkil}/blub.gltf' --validation --size 128x128 -o '${_vkil}/blub.png' --force")
  set_tests_properties(render_with_vk_instance_layers PROPERTIES
    ENVIRONMENT "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation")
endif()
# rtmesh bake's progress (stage, charts done / total on a terminal; quiet with --json or a pipe)
# and --json stage times that add up to the total (issue 14).
if(TARGET rtmesh AND Python3_Interpreter_FOUND)
  add_test(NAME bake_progress
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/bake_progress.py $<TARGET_FILE:rtmesh>
            ${RTMESH_DATA_DIR}/spot.obj ${CMAKE_CURRENT_BINARY_DIR}/bake_progress)
endif()
# The include rules of docs/DESIGN.md "Parts" (rt_mesh never includes Vulkan,
# GLFW or the engine; the engine never CGAL, CLP, OpenSubdiv or Eigen; the
# runtime never the bake; samples never CGAL; third-party headers only in the
# units that own them), and a self-test that plants each forbidden include.
if(Python3_Interpreter_FOUND)
  add_test(NAME include_rules
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/include_rules.py ${PROJECT_SOURCE_DIR} --self-test)
endif()
if(RTMESH_FUZZ)
  add_subdirectory(fuzz)
endif()

# Issue 7: cmake --install this build to a temporary prefix, build samples/embed as a separate
# project with find_package(rtmesh) against it, run it (its own VkInstance/VkDevice, lavapipe)
# and check its PNG. Uses the libraries and shaders of this build (ALL), not the in-tree embed.
set(_rtmesh_embed_args -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
if(RTMESH_SANITIZE)
  list(APPEND _rtmesh_embed_args "-DCMAKE_CXX_FLAGS=-fsanitize=${RTMESH_SANITIZE} -fno-omit-frame-pointer"
       "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${RTMESH_SANITIZE}")
endif()
add_test(NAME install_and_embed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/install_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/install_and_embed ${_rtmesh_embed_args})
set_tests_properties(install_and_embed PROPERTIES TIMEOUT 600)
