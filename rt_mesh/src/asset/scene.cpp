// Welding attribute vertices to topological vertices (asset/scene.h).
#include "rt_mesh/asset/scene.h"

#include <cstring>
#include <unordered_map>
#include <unordered_set>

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

std::vector<std::uint32_t> attribute_weld(const SourcePrimitive& primitive) {
  const std::size_t n = primitive.mesh.positions.size();
  std::vector<std::uint32_t> weld =
      primitive.weld.size() == n ? primitive.weld : compute_weld(primitive.mesh.positions);
  const std::vector<float>* attrs[3] = {&primitive.texcoords, &primitive.normals, &primitive.colors};
  const std::size_t width[3] = {2, 3, 4};
  bool any = false;
  for (int a = 0; a < 3; ++a) any = any || attrs[a]->size() == width[a] * n;
  if (!any) return weld;
  // Key: the position's representative and the attribute bits.
  auto hash_of = [&](std::uint32_t v) {
    std::uint64_t h = 1469598103934665603ull ^ weld[v];
    for (int a = 0; a < 3; ++a) {
      if (attrs[a]->size() != width[a] * n) continue;
      for (std::size_t c = 0; c < width[a]; ++c) {
        float f = (*attrs[a])[v * width[a] + c];
        if (f == 0) f = 0;
        std::uint32_t b;
        std::memcpy(&b, &f, sizeof b);
        h = (h ^ b) * 1099511628211ull;
      }
    }
    return std::size_t(h);
  };
  auto same = [&](std::uint32_t u, std::uint32_t v) {
    if (weld[u] != weld[v]) return false;
    for (int a = 0; a < 3; ++a) {
      if (attrs[a]->size() != width[a] * n) continue;
      for (std::size_t c = 0; c < width[a]; ++c) {
        float x = (*attrs[a])[u * width[a] + c], y = (*attrs[a])[v * width[a] + c];
        if (x == 0) x = 0;
        if (y == 0) y = 0;
        if (std::memcmp(&x, &y, sizeof x) != 0) return false;
      }
    }
    return true;
  };
  struct Hash {
    const decltype(hash_of)* f;
    std::size_t operator()(std::uint32_t v) const { return (*f)(v); }
  };
  struct Eq {
    const decltype(same)* f;
    bool operator()(std::uint32_t u, std::uint32_t v) const { return (*f)(u, v); }
  };
  std::unordered_set<std::uint32_t, Hash, Eq> first(n, Hash{&hash_of}, Eq{&same});
  std::vector<std::uint32_t> out(n);
  for (std::uint32_t v = 0; v < n; ++v) out[v] = *first.insert(v).first;
  return out;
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
