// libFuzzer target: the asset loader (rt_mesh/asset.h) on arbitrary bytes.
//
// The bytes are written to a file in a private temporary folder (the loader
// reads files, and resolves buffer URIs against the file's folder) named by
// their content: "glTF" magic -> .glb, '{' first -> .gltf, otherwise .obj.
// .gltf/.glb go through load_asset() (container, JSON, accessors, primitives,
// extras.rtmesh), .obj through load_source(). A loaded asset small enough is
// also rebuilt and verified (CGAL on whatever uv and weights the input holds).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_input_file.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/runtime/verify.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::make_input_dir("fuzz_asset");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* ext = ".obj";
  if (size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F') ext = ".glb";
  else if (size >= 1 && data[0] == '{') ext = ".gltf";
  const std::filesystem::path path = fuzz::write_input(data, size, std::string("input") + ext);
  rtm::LoadLimits limits;
  limits.max_buffer_bytes = 1u << 20;  // keep the fuzzer's memory small
  if (std::string(ext) == ".obj") {
    auto scene = rtm::load_source(path, limits);
    if (scene) {
      for (const auto& p : scene->primitives) (void)rtm::welded_mesh(p);
    }
  } else {
    auto asset = rtm::load_asset(path, limits);
    if (asset) {
      std::size_t points = 0;
      for (const auto& p : asset->primitives)
        for (const auto& c : p.baked.charts) points += c.vertices.size();
      if (points <= 2000)
        for (const auto& p : asset->primitives)
          (void)rtm::verify_charts(p.baked.charts, p.source.mesh.triangles, p.source.weld);
    }
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
