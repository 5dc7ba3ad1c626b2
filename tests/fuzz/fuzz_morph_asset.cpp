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

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {
std::filesystem::path g_dir;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "rtmesh_fuzz_morph.XXXXXX").string();
  if (!mkdtemp(tmpl.data())) {
    std::perror("mkdtemp");
    std::abort();
  }
  g_dir = tmpl;
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(g_dir, ec);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  const std::filesystem::path path = g_dir / (glb ? "input.glb" : "input.gltf");
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
  }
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
