// libFuzzer target: the rebuild of a baked asset whose charts were altered
// (issue 17): blub_lowres baked once at start-up; each input is a list of
// 8-byte edits — flip a bit of a chart's uv or weight, swap two of its
// vertices, move a boundary entry — applied to a copy, then load's checks
// (check_baked) and, if they pass, PrimitiveRebuilder at levels and views
// taken from the input, with its index list written into index_capacity().
// Never a crash, never more indices than the capacity; a fallback must give
// exactly the stored triangles.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {
std::optional<rtm::AssetPrimitive> g_clean;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  auto scene = rtm::load_source(std::filesystem::path(RTMESH_DATA_DIR) / "blub_lowres.obj");
  if (!scene) std::abort();
  rtm::AssetPrimitive p;
  p.source = scene->primitives.front();
  auto b = rtm::bake_primitive(p.source, {});
  if (!b) std::abort();
  p.baked = std::move(b).value();
  g_clean = std::move(p);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rtm::AssetPrimitive p = *g_clean;
  const std::size_t K = p.baked.charts.size();
  std::vector<rtm::Selection> sels{{1.0f}};
  for (std::size_t i = 0; i + 8 <= size && i < 8 * 64; i += 8) {
    const std::uint8_t op = data[i];
    std::uint16_t chart, a;
    std::uint32_t b;
    std::memcpy(&chart, data + i + 1, 2);
    std::memcpy(&a, data + i + 3, 2);
    b = std::uint32_t(data[i + 5]) | (std::uint32_t(data[i + 6]) << 8) | (std::uint32_t(data[i + 7]) << 16);
    rtm::BakedChart& ch = p.baked.charts[chart % K];
    const std::size_t n = ch.vertices.size();
    switch (op % 6) {
      case 0: {  // a bit of a uv value
        std::uint32_t bits;
        std::memcpy(&bits, &ch.uv[a % (2 * n)], 4);
        bits ^= 1u << (b % 32);
        std::memcpy(&ch.uv[a % (2 * n)], &bits, 4);
        break;
      }
      case 1: {  // a bit of a weight
        std::uint32_t bits;
        std::memcpy(&bits, &ch.weights[a % n], 4);
        bits ^= 1u << (b % 32);
        std::memcpy(&ch.weights[a % n], &bits, 4);
        break;
      }
      case 2:  // two chart vertices trade places
        std::swap(ch.vertices[a % n], ch.vertices[b % n]);
        break;
      case 3:  // a boundary entry points elsewhere
        if (!ch.boundary.empty()) ch.boundary[a % ch.boundary.size()] = std::uint32_t(b % n);
        break;
      case 4:  // a level
        sels.push_back({float(a) / 65535.0f});
        break;
      default: {  // a view
        rtm::Selection s;
        s.pixel_error = 0.25f + float(a % 64) / 8.0f;
        s.eye = p.source.mesh.positions[b % p.source.mesh.positions.size()];
        s.eye.z += double(chart % 16) * 0.25;
        sels.push_back(s);
      }
    }
  }
  if (!rtm::check_baked(p.baked, p.source.mesh.positions.size(), p.source.mesh.triangles.size(), "fuzz")) return 0;
  const rtm::LodKeys keys = rtm::primitive_keys(p);
  rtm::PrimitiveRebuilder r(p, keys);
  std::vector<std::uint32_t> idx(r.index_capacity());
  for (const rtm::Selection& s : sels) {
    r.rebuild(s);
    if (r.index_count() > r.index_capacity()) std::abort();
    const std::size_t count = r.write_indices(idx);
    if (!r.fallback().empty() && count != 3 * p.source.mesh.triangles.size()) std::abort();
  }
  return 0;
}
