// libFuzzer target: morph assets (extras.rtmesh.morph and the glTF morph
// target) with mutated accessors: the bytes as a .glb (seeded with baked morph
// assets), load_asset(), then for a small morph the evaluation at t = 0, 0.5
// and 1 and the index assembly, as an engine instance runs them.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_input_file.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::make_input_dir("fuzz_morph");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  const std::filesystem::path path = fuzz::write_input(data, size, (glb ? "input.glb" : "input.gltf"));
  rtm::LoadLimits limits;
  limits.max_buffer_bytes = 1u << 20;
  auto asset = rtm::load_asset(path, limits);
  if (asset) {
    for (const rtm::AssetPrimitive& p : asset->primitives) {
      if (p.source.mesh.positions.size() > 4000) continue;
      const rtm::LodKeys keys = rtm::primitive_keys(p);
      rtm::PrimitiveRebuilder r(p, keys);
      std::vector<std::uint32_t> idx(r.index_capacity());
      for (float t : {0.0f, 0.5f, 1.0f}) {
        r.rebuild({1.0f, t});
        if (r.index_count() > r.index_capacity()) std::abort();
        (void)r.write_indices(idx);
      }
    }
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
