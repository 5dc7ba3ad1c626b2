# Engine tests: headless lavapipe with the Khronos validation layer required.
rtmesh_test(engine_test
  context_test.cpp
  render_test.cpp
  external_test.cpp
  rt_mesh_instance_test.cpp
  rt_frame_test.cpp
  window_test.cpp
  LIBS rtmesh::engine)
# Frames the tests write (PNG), inside the build folder.
# The embedding test uses the host setup of samples/embed (raw Vulkan).
target_include_directories(engine_test PRIVATE ${PROJECT_SOURCE_DIR}/samples/embed)
target_compile_definitions(engine_test PRIVATE RTMESH_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output"
  RTMESH_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)
# samples/walkthrough headless smoke run (bake, frames with validation, one-line errors).
if(TARGET walkthrough AND TARGET rtmesh)
  add_test(NAME walkthrough_headless
    COMMAND ${PROJECT_SOURCE_DIR}/samples/walkthrough/smoke.sh $<TARGET_FILE:rtmesh> $<TARGET_FILE:walkthrough>
            ${PROJECT_SOURCE_DIR} ${RTMESH_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/walkthrough_smoke)
  set_tests_properties(walkthrough_headless PROPERTIES TIMEOUT 300)
endif()
