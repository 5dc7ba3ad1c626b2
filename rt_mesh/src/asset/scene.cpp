// Welding attribute vertices to topological vertices (asset/scene.h).
#include "rt_mesh/asset/scene.h"

#include <cstring>
#include <unordered_map>

namespace rtm {

std::vector<std::uint32_t> compute_weld(std::span<const Vec3> positions) {
  struct Key {
    std::array<std::uint64_t, 3> bits;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t b : k.bits) h = (h ^ b) * 1099511628211ull + (b >> 29);
      return std::size_t(h);
    }
  };
  auto bits = [](double d) {
    if (d == 0) d = 0;  // -0 and +0 are the same position
    std::uint64_t b;
    std::memcpy(&b, &d, sizeof b);
    return b;
  };
  std::unordered_map<Key, std::uint32_t, Hash> first;
  first.reserve(positions.size());
  std::vector<std::uint32_t> weld(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3& p = positions[i];
    weld[i] = first.try_emplace(Key{{bits(p.x), bits(p.y), bits(p.z)}}, std::uint32_t(i)).first->second;
  }
  return weld;
}

Mesh welded_mesh(const SourcePrimitive& primitive) {
  Mesh out;
  out.positions = primitive.mesh.positions;
  out.triangles = primitive.mesh.triangles;
  if (primitive.weld.size() != primitive.mesh.positions.size()) return out;
  for (Tri& t : out.triangles)
    for (std::uint32_t& v : t)
      if (v < primitive.weld.size()) v = primitive.weld[v];
  return out;
}

void weld_identity(SourcePrimitive& primitive) {
  primitive.weld.resize(primitive.mesh.positions.size());
  for (std::uint32_t i = 0; i < primitive.weld.size(); ++i) primitive.weld[i] = i;
}

}  // namespace rtm
