// libFuzzer target: the OBJ reader (asset/obj.h read_obj, through
// load_source: positions, faces, texture coordinates and their seam
// vertices), then the weld, the attribute weld and the manifold check that
// `rtmesh bake` runs first.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_input_file.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/core/topology.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::make_input_dir("fuzz_obj");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = fuzz::write_input(data, size, "input.obj");
  auto scene = rtm::load_source(path);
  if (scene) {
    for (const auto& p : scene->primitives) {
      if (p.texcoords.size() != 2 * p.mesh.positions.size() && !p.texcoords.empty()) std::abort();
      const rtm::Mesh welded = rtm::welded_mesh(p);
      (void)rtm::attribute_weld(p);
      if (welded.triangles.size() <= 20000) (void)rtm::check_manifold(welded, true);
    }
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
