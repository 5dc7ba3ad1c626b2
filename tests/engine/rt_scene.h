// Shared helpers of the RT mesh frame tests: a validated lavapipe fixture,
// baked test assets (baked once per process through the real write/load
// path), a camera that fits the bounding sphere, image masks.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "engine/render/target.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/triangulation.h"
#include "test_scene.h"

namespace rtm::engine::test {

/// Bakes tests/data/meshes/NAME as `rtmesh bake` does (bake_primitive,
/// default options: charts, LOD keys, the greedy removal order), writes the
/// asset into the test output folder and loads it back. Cached per process. Fails the test on error.
inline Result<Asset> baked_asset(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, Asset> cache;
  std::lock_guard lock(mutex);
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  const std::filesystem::path in = std::filesystem::path(RTMESH_DATA_DIR) / name;
  auto scene = load_source(in);
  if (!scene) return scene.error();
  std::vector<BakedMesh> baked;
  for (SourcePrimitive& p : scene->primitives) {
    auto b = bake_primitive(p, PrimitiveBakeOptions{});  // what rtmesh bake stores: keys, removal order, errors
    if (!b) return make_error(name + ": " + b.error().message);
    baked.push_back(std::move(b).value());
  }
  const std::filesystem::path out = output_path("asset_" + std::filesystem::path(name).stem().string() + ".gltf");
  if (Status s = write_asset(*scene, baked, out); !s) return s.error();
  auto asset = load_asset(out);
  if (!asset) return asset.error();
  if (asset->primitives.empty()) return make_error(name + ": no primitives");
  return cache.emplace(name, std::move(asset).value()).first->second;
}

/// The first primitive of baked_asset(name).
inline Result<AssetPrimitive> baked_primitive(const std::string& name) {
  auto a = baked_asset(name);
  if (!a) return a.error();
  return a->primitives.front();
}

/// A morph asset between two test meshes with committed pairs
/// (tests/data/morph/PAIRS), baked, written and loaded back. Cached.
inline Result<AssetPrimitive> morph_primitive(const std::string& src, const std::string& dst,
                                              const std::string& pairs_file) {
  static std::mutex mutex;
  static std::map<std::string, AssetPrimitive> cache;
  std::lock_guard lock(mutex);
  if (auto it = cache.find(pairs_file); it != cache.end()) return it->second;
  const std::filesystem::path data = RTMESH_DATA_DIR;
  auto a = load_obj(data / src);
  if (!a) return a.error();
  auto b = load_obj(data / dst);
  if (!b) return b.error();
  auto pairs = load_pairs(std::filesystem::path(RTMESH_TEST_DATA_DIR) / "morph" / pairs_file);
  if (!pairs) return pairs.error();
  auto m = morph_bake(drop_unused_vertices(*a), drop_unused_vertices(*b), *pairs);
  if (!m) return m.error();
  const std::filesystem::path out = output_path("morph_" + std::filesystem::path(pairs_file).stem().string() + ".glb");
  if (Status s = write_morph_asset(*m, out); !s) return s.error();
  auto asset = load_asset(out);
  if (!asset) return asset.error();
  if (asset->primitives.empty() || !asset->primitives.front().morph) return make_error(out.string() + ": no morph");
  return cache.emplace(pairs_file, asset->primitives.front()).first->second;
}

/// Camera looking at the sphere from direction `from` (need not be
/// normalized), the sphere filling `fill` of the smaller image side.
inline glm::mat4 fit_camera(glm::vec3 center, float radius, glm::vec3 from, float aspect = 1.0f, float fill = 0.9f) {
  const float fovy = glm::radians(40.0f);
  float half = std::tan(fovy / 2);
  if (aspect < 1.0f) half *= aspect;
  const float dist = radius / std::sin(std::atan(half * fill));
  const glm::vec3 dir = glm::normalize(from);
  const glm::vec3 up = std::abs(dir.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  return view_projection(center + dir * dist, center, up, fovy, aspect, dist * 0.05f, dist + 2 * radius);
}

/// A Context with validation (and synchronization validation), a Device and
/// a Renderer; TearDown requires zero validation messages and zero live
/// objects after the test's objects are gone.
class ValidatedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ContextOptions opt;
    opt.validation = true;
    opt.synchronization_validation = sync_validation();
    auto ctx = Context::create(opt);
    ASSERT_TRUE(ctx.ok()) << ctx.error().message;
    context_ = std::move(ctx).value();
    auto dev = Device::create(*context_);
    ASSERT_TRUE(dev.ok()) << dev.error().message;
    device_ = std::move(dev).value();
    auto ren = Renderer::create(*device_);
    ASSERT_TRUE(ren.ok()) << ren.error().message;
    renderer_ = std::move(ren).value();
  }
  void TearDown() override {
    release();
    renderer_.reset();
    if (device_) {
      ASSERT_TRUE(device_->wait_idle().ok());
      EXPECT_EQ(device_->live_objects(), 0) << "objects outlived the test";
    }
    device_.reset();
    if (context_) {
      EXPECT_EQ(context_->debug_messages().count(), 0u)
          << "validation messages:\n" << context_->debug_messages().to_string();
    }
    context_.reset();
  }
  /// Drop the test's own GPU objects (instances, targets) here.
  virtual void release() {}
  virtual bool sync_validation() const { return true; }

  std::unique_ptr<Context> context_;
  std::unique_ptr<Device> device_;
  std::unique_ptr<Renderer> renderer_;
};

/// One flag per pixel.
struct Mask {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> on;
  bool at(int x, int y) const {
    return x >= 0 && y >= 0 && x < int(width) && y < int(height) && on[std::size_t(y) * width + std::size_t(x)];
  }
  std::size_t count() const {
    std::size_t n = 0;
    for (auto v : on) n += v;
    return n;
  }
};

/// Pixels that are not (within tol) the color `bg`.
inline Mask not_color(const CpuImage& img, std::array<uint8_t, 4> bg, int tol = 2) {
  Mask m{img.width, img.height, std::vector<uint8_t>(std::size_t(img.width) * img.height, 0)};
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) m.on[std::size_t(y) * img.width + x] = !near_color(img.pixel(x, y), bg, tol);
  return m;
}

/// Erosion by a disc of radius r (pixels): on iff every pixel within r is on.
inline Mask erode(const Mask& m, int r) {
  Mask out{m.width, m.height, std::vector<uint8_t>(m.on.size(), 0)};
  for (int y = 0; y < int(m.height); ++y)
    for (int x = 0; x < int(m.width); ++x) {
      bool all = m.at(x, y);
      for (int dy = -r; dy <= r && all; ++dy)
        for (int dx = -r; dx <= r && all; ++dx)
          if (dx * dx + dy * dy <= r * r && !m.at(x + dx, y + dy)) all = false;
      out.on[std::size_t(y) * m.width + std::size_t(x)] = all;
    }
  return out;
}

/// The mask with its holes filled: every off pixel that no 4-connected path
/// of off pixels joins to the image border turns on (the outer silhouette).
inline Mask fill_holes(const Mask& m) {
  Mask out{m.width, m.height, std::vector<uint8_t>(m.on.size(), 1)};
  std::vector<std::pair<int, int>> stack;
  auto push = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= int(m.width) || y >= int(m.height)) return;
    const std::size_t i = std::size_t(y) * m.width + std::size_t(x);
    if (m.on[i] || !out.on[i]) return;
    out.on[i] = 0;
    stack.emplace_back(x, y);
  };
  for (int x = 0; x < int(m.width); ++x) push(x, 0), push(x, int(m.height) - 1);
  for (int y = 0; y < int(m.height); ++y) push(0, y), push(int(m.width) - 1, y);
  while (!stack.empty()) {
    auto [x, y] = stack.back();
    stack.pop_back();
    push(x + 1, y), push(x - 1, y), push(x, y + 1), push(x, y - 1);
  }
  return out;
}

inline Mask operator&(const Mask& a, const Mask& b) {
  Mask out = a;
  for (std::size_t i = 0; i < out.on.size(); ++i) out.on[i] = a.on[i] && b.on[i];
  return out;
}

/// FNV-1a over 32-bit words.
/// A hash of the triangle set an index list holds (each triangle rotated to
/// its smallest id, winding kept, then sorted): the incremental rebuild keeps
/// each chart's triangulation alive, so its triangle order is its own.
inline uint64_t hash_indices(std::span<const uint32_t> v) {
  std::vector<Tri> tris;
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) tris.push_back({v[i], v[i + 1], v[i + 2]});
  uint64_t h = 1469598103934665603ull;
  for (const Tri& t : canonical_triangles(tris))
    for (uint32_t x : t)
      for (int b = 0; b < 4; ++b) {
        h ^= (x >> (8 * b)) & 0xffu;
        h *= 1099511628211ull;
      }
  return h ^ v.size();
}

}  // namespace rtm::engine::test
