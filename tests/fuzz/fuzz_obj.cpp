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

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/core/topology.h"

namespace {
std::filesystem::path g_dir;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "rtmesh_fuzz_obj.XXXXXX").string();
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
  const std::filesystem::path path = g_dir / "input.obj";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
  }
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
