# libFuzzer targets (issue 8): the asset loader and the regularize JSON reader.
# Configured only with -DRTMESH_FUZZ=ON and clang, e.g. (tests/fuzz/smoke.sh does this):
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DRTMESH_FUZZ=ON -DRTMESH_SANITIZE=address,undefined
#   ninja -C build-fuzz fuzz_asset fuzz_regularize_json
#   build-fuzz/bin/fuzz_asset -max_total_time=300 tests/fuzz/corpus/fuzz_asset
option(RTMESH_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(NOT RTMESH_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "RTMESH_FUZZ needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}: fuzz targets skipped")
  return()
endif()

# Coverage feedback inside the library's parts, not only in the harness.
foreach(part rtmesh_core rtmesh_weights rtmesh_asset rtmesh_runtime rtmesh_bake)
  target_compile_options(${part} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

function(rtmesh_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rtmesh::rt_mesh rtmesh_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

# tinygltf compiled here once, instrumented (the Debian shared library is not):
# its definitions take precedence over libtinygltf.so's in the fuzz executables.
add_library(rtmesh_fuzz_tinygltf OBJECT tinygltf_impl.cpp)
target_link_libraries(rtmesh_fuzz_tinygltf PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_compile_options(rtmesh_fuzz_tinygltf PRIVATE -fsanitize=fuzzer-no-link)
rtmesh_fuzzer(fuzz_asset fuzz_asset.cpp $<TARGET_OBJECTS:rtmesh_fuzz_tinygltf>)
target_link_libraries(fuzz_asset PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
rtmesh_fuzzer(fuzz_regularize_json fuzz_regularize_json.cpp)

# Issue 17: the OBJ reader, the pairs JSON, morph assets with mutated
# accessors, and the rebuild of a baked asset with altered charts.
rtmesh_fuzzer(fuzz_obj fuzz_obj.cpp)
rtmesh_fuzzer(fuzz_pairs_json fuzz_pairs_json.cpp)
rtmesh_fuzzer(fuzz_morph_asset fuzz_morph_asset.cpp $<TARGET_OBJECTS:rtmesh_fuzz_tinygltf>)
target_link_libraries(fuzz_morph_asset PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
rtmesh_fuzzer(fuzz_rebuild fuzz_rebuild.cpp)
target_compile_definitions(fuzz_rebuild PRIVATE RTMESH_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data/meshes")
