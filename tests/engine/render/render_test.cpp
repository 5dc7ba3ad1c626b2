// Offscreen frames on lavapipe with validation: an icosphere drawn, read back,
// checked and written as PNG; zero validation messages required.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/ext/matrix_transform.hpp>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/materials.h"
#include "engine/render/renderer.h"
#include "engine/render/target.h"
#include "engine/rt/rt_mesh_instance.h"
#include "rt_mesh/runtime/morph_eval.h"
#include "rt_scene.h"
#include "test_scene.h"

namespace rtm::engine {
namespace {

using test::luminance;
using test::near_color;

constexpr uint32_t kSize = 256;

// Validation (and synchronization validation) on; TearDown requires zero
// messages and zero live objects (test::ValidatedTest).
class RenderTest : public test::ValidatedTest {
 protected:
  /// One frame of `m` in a kSize x kSize target, read back and written as
  /// output/NAME; `result` receives the draw's result.
  Result<CpuImage> frame(const test::Mesh& m, const DrawParams& p, const char* name, DrawResult* result = nullptr) {
    auto mesh = upload_mesh(*device_, m.vertices, m.indices);
    if (!mesh) return mesh.error();
    auto target = renderer_->create_target(kSize, kSize);
    if (!target) return target.error();
    auto drawn = renderer_->draw_indexed(*target, *mesh, p);
    if (!drawn) return drawn.error();
    if (result) *result = *drawn;
    auto img = renderer_->read_back(*target);
    if (!img) return img.error();
    if (Status s = write_png(*img, test::output_path(name)); !s) return s.error();
    return img;
  }
};

// Inside the silhouette (a disc of 0.8 of its radius): never the clear color.
// Corners: exactly the clear color.
::testing::AssertionResult sphere_frame_ok(const CpuImage& img, const glm::vec4& clear) {
  const auto bg = test::to_rgba8(clear);
  const float c = (static_cast<float>(img.width) - 1) / 2;
  // Unit sphere at distance 3, fovy 45: silhouette radius tan(asin(1/3))/tan(22.5) of half-height.
  const float radius = std::tan(std::asin(1.0f / 3.0f)) / std::tan(glm::radians(22.5f)) * img.height / 2;
  int inside = 0;
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) {
      const float r = std::hypot(static_cast<float>(x) - c, static_cast<float>(y) - c);
      if (r < 0.8f * radius) {
        ++inside;
        if (near_color(img.pixel(x, y), bg))
          return ::testing::AssertionFailure() << "background at (" << x << "," << y << ") inside the silhouette";
      }
      if (r > 1.1f * radius && !near_color(img.pixel(x, y), bg))
        return ::testing::AssertionFailure() << "non-background at (" << x << "," << y << ") outside the silhouette";
    }
  for (auto [x, y] : {std::pair{0u, 0u}, {img.width - 1, 0u}, {0u, img.height - 1}, {img.width - 1, img.height - 1}})
    if (!near_color(img.pixel(x, y), bg)) return ::testing::AssertionFailure() << "corner not clear color";
  if (inside < 1000) return ::testing::AssertionFailure() << "silhouette too small";
  return ::testing::AssertionSuccess();
}

TEST_F(RenderTest, IcosphereLitFromUpperLeft) {
  DrawParams p;
  p.view_proj = test::front_camera();
  p.light_dir = {1.0f, -1.0f, -1.0f};  // light comes from the upper left, in front
  p.clear_color = {0.1f, 0.2f, 0.3f, 1.0f};
  auto img = frame(test::icosphere(3), p, "icosphere_lit.png");
  ASSERT_TRUE(img.ok()) << img.error().message;

  EXPECT_TRUE(sphere_frame_ok(*img, p.clear_color));
  // Orientation (y up, outward normals, front faces): the upper-left quadrant
  // faces the light and is the brightest; the lower-right the darkest.
  const int ul = luminance(img->pixel(88, 88)), ur = luminance(img->pixel(168, 88));
  const int ll = luminance(img->pixel(88, 168)), lr = luminance(img->pixel(168, 168));
  EXPECT_GT(ul, ur);
  EXPECT_GT(ul, ll);
  EXPECT_GT(ur, lr);
  EXPECT_GT(ll, lr);
  EXPECT_EQ(img->pixel(128, 128)[3], 255);
}

TEST_F(RenderTest, WireframeOverlayAndChartColors) {
  DrawParams p;
  p.view_proj = test::front_camera();
  p.chart_colors = true;
  p.wireframe = true;
  DrawResult drawn;
  auto img = frame(test::icosphere(2), p, "icosphere_wire_charts.png", &drawn);
  ASSERT_TRUE(img.ok()) << img.error().message;
  EXPECT_TRUE(sphere_frame_ok(*img, p.clear_color));
  if (!renderer_->wireframe_supported()) {
    EXPECT_TRUE(drawn.wireframe_skipped);
    GTEST_SKIP() << "device has no fillModeNonSolid: wireframe overlay skipped";
  }
  EXPECT_TRUE(drawn.wireframe_drawn);
  // Line pixels are the overlay's dark color (0.06, 0.06, 0.08).
  int dark = 0;
  for (uint32_t y = 64; y < 192; ++y)
    for (uint32_t x = 64; x < 192; ++x)
      if (near_color(img->pixel(x, y), test::to_rgba8({0.06f, 0.06f, 0.08f, 1.0f}), 1)) ++dark;
  EXPECT_GT(dark, 500) << "no wireframe lines visible";
}

// The morph path (MorphMesh::path_offsets) is added on the GPU as on the
// CPU: spot -> bunny at t = 0.4 (between path keys) drawn from the asset's
// vertices (mesh.vert adds the weighted offsets) and from positions the CPU
// computed (morph_positions, drawn as a static mesh) give the same picture,
// and the straight blend (the draw without its path buffer: the static
// pipeline, zero offsets) a visibly different one.
TEST_F(RenderTest, MorphPathDrawnOnTheGpuAsOnTheCpu) {
  auto prim = test::morph_primitive("spot.obj", "bunny.obj", "spot_bunny.pairs.json");
  ASSERT_TRUE(prim.ok()) << prim.error().message;
  const MorphMesh& m = *prim->morph;
  ASSERT_EQ(m.path_keys, kMaxMorphPathKeys);
  const double t = 0.4;
  std::vector<uint32_t> idx;
  for (const Tri& f : morph_triangles(m, t)) idx.insert(idx.end(), f.begin(), f.end());
  const std::vector<MeshVertex> asset = rt_mesh_vertices(*prim);
  std::vector<MeshVertex> cpu = asset;
  const std::vector<Vec3> at = morph_positions(m, t);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t v = 0; v < cpu.size(); ++v) {
    cpu[v].position = cpu[v].target = glm::vec3(glm::dvec3(at[v].x, at[v].y, at[v].z));
    lo = glm::min(lo, cpu[v].position), hi = glm::max(hi, cpu[v].position);
  }
  auto gpu_mesh = upload_mesh(*device_, asset, idx);
  auto cpu_mesh = upload_mesh(*device_, cpu, idx);
  ASSERT_TRUE(gpu_mesh.ok() && cpu_mesh.ok());
  const std::vector<MeshPath> path = rt_mesh_path(*prim);
  ASSERT_EQ(path.size(), asset.size());
  auto path_buffer = device_->create_buffer(
      {path.size() * sizeof(MeshPath), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryUsage::upload, path.data()});
  ASSERT_TRUE(path_buffer.ok()) << path_buffer.error().message;
  const Similarity s = similarity_at(m.end_pose, t);  // the asset's blend runs before its end pose
  glm::mat4 pose(1.0f);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose[c][r] = float(s.scale * s.rotation[std::size_t(3 * r + c)]);
    pose[3][r] = float(s.translation[std::size_t(r)]);
  }
  DrawParams p;
  p.view_proj = test::fit_camera((lo + hi) * 0.5f, glm::length(hi - lo) * 0.5f, {0.4f, 0.2f, 1.0f});
  auto draw = [&](const GpuMesh& mesh, glm::mat4 model, uint32_t keys, VkBuffer offsets, const char* name) {
    auto target = renderer_->create_target(kSize, kSize);
    EXPECT_TRUE(target.ok());
    const MeshDraw d{mesh.vertices.vk(), mesh.indices.vk(), mesh.index_count, float(t), model, nullptr, false, keys, offsets};
    auto drawn = renderer_->draw(*target, std::span<const MeshDraw>(&d, 1), p);
    EXPECT_TRUE(drawn.ok());
    auto img = renderer_->read_back(*target);
    EXPECT_TRUE(img.ok());
    EXPECT_TRUE(write_png(*img, test::output_path(name)).ok());
    return std::move(img).value();
  };
  const CpuImage on_gpu = draw(*gpu_mesh, pose, m.path_keys, path_buffer->vk(), "morph_path_gpu.png");
  const CpuImage on_cpu = draw(*cpu_mesh, glm::mat4(1.0f), 0, VK_NULL_HANDLE, "morph_path_cpu.png");
  const CpuImage straight = draw(*gpu_mesh, pose, m.path_keys, VK_NULL_HANDLE, "morph_path_straight.png");
  auto differ = [](const CpuImage& a, const CpuImage& b) {
    std::size_t n = 0;
    for (uint32_t y = 0; y < a.height; ++y)
      for (uint32_t x = 0; x < a.width; ++x) n += !near_color(a.pixel(x, y), b.pixel(x, y), 24);
    return n;
  };
  const std::size_t same = differ(on_gpu, on_cpu), moved = differ(on_gpu, straight);
  RecordProperty("pixels_gpu_vs_cpu", std::to_string(same));
  RecordProperty("pixels_path_vs_straight", std::to_string(moved));
  EXPECT_LT(same, 60u) << "the GPU's path differs from morph_positions";
  EXPECT_GT(moved, 20 * std::max<std::size_t>(same, 10)) << "the path moved nothing visible";
}

TEST_F(RenderTest, ManyFramesWithIndexSwapsAndMorph) {
  // Exercises the frames in flight: new index lists every frame (the rebuild's
  // publish path) retire old buffers while earlier frames may still run.
  const test::Mesh fine = test::icosphere(3);
  const test::Mesh coarse_src = test::icosphere(1);  // its vertices are the first ones of `fine`
  auto mesh = upload_mesh(*device_, fine.vertices, fine.indices);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  auto target = renderer_->create_target(kSize, kSize);
  ASSERT_TRUE(target.ok()) << target.error().message;
  DrawParams p;
  p.view_proj = test::front_camera();
  for (int frame = 0; frame < 8; ++frame) {
    const auto& idx = (frame % 2) ? coarse_src.indices : fine.indices;
    ASSERT_TRUE(replace_indices(*device_, *mesh, idx).ok());
    p.morph_t = static_cast<float>(frame) / 7.0f;
    auto drawn = renderer_->draw_indexed(*target, *mesh, p);
    ASSERT_TRUE(drawn.ok()) << drawn.error().message;
  }
  auto img = renderer_->read_back(*target);
  ASSERT_TRUE(img.ok()) << img.error().message;
  ASSERT_TRUE(write_png(*img, test::output_path("ellipsoid_morph_t1.png")).ok());
  // t = 1: the ellipsoid is 1.3 wide and 0.6 tall: center covered, top center not.
  const auto bg = test::to_rgba8(p.clear_color);
  EXPECT_FALSE(near_color(img->pixel(128, 128), bg));
  EXPECT_FALSE(near_color(img->pixel(128 + 100, 128), bg));  // beyond the unit sphere's silhouette
  EXPECT_TRUE(near_color(img->pixel(128, 128 - 90), bg));
}

TEST_F(RenderTest, BadInputIsAnError) {
  const test::Mesh m = test::icosphere(0);
  std::vector<uint32_t> bad = m.indices;
  bad[7] = 1000;
  auto mesh = upload_mesh(*device_, m.vertices, bad);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.error().message.find("indices[7]"), std::string::npos) << mesh.error().message;
  std::vector<uint32_t> two = {0, 1};
  EXPECT_FALSE(upload_mesh(*device_, m.vertices, two).ok());
  EXPECT_FALSE(upload_mesh(*device_, {}, m.indices).ok());

  auto missing = Renderer::create(*device_, {"/nonexistent/shaders"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("mesh.vert.spv"), std::string::npos) << missing.error().message;

  auto target = renderer_->create_target(0, 16);
  EXPECT_FALSE(target.ok());
  auto fresh = renderer_->create_target(8, 8);
  ASSERT_TRUE(fresh.ok());
  EXPECT_FALSE(renderer_->read_back(*fresh).ok());  // nothing rendered yet
  CpuImage empty;
  EXPECT_FALSE(write_png(empty, test::output_path("empty.png")).ok());
}


// A quad facing the camera, uv (0,0) lower left to (1,1) upper right, drawn
// with a 2x2 texture (red, green / blue, white; NEAREST) and a factor; a
// second draw of the same buffers moved by its model matrix.
TEST_F(RenderTest, TexturedMaterialAndModelMatrix) {
  std::vector<MeshVertex> v(4);
  const glm::vec2 uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const glm::vec3 pos[4] = {{-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};
  for (int i = 0; i < 4; ++i) {
    v[std::size_t(i)].position = v[std::size_t(i)].target = pos[i];
    v[std::size_t(i)].uv = uv[i];
  }
  const std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
  auto mesh = upload_mesh(*device_, v, idx);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  CpuImage tex;
  tex.width = tex.height = 2;
  // Row 0 is v = 0 (glTF: the first row is the top of the image, uv (0,0)).
  tex.rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  MaterialCreateInfo mi;
  mi.base_color = &tex;
  mi.base_color_factor = {1.0f, 1.0f, 1.0f, 1.0f};
  mi.sampling = gltf_sampling(9728, 9728, 33071, 33071);
  auto material = renderer_->create_material(mi);
  ASSERT_TRUE(material.ok()) << material.error().message;
  MaterialCreateInfo half;
  half.base_color_factor = {0.5f, 0.5f, 0.5f, 1.0f};  // no texture: the factor alone
  auto plain = renderer_->create_material(half);
  ASSERT_TRUE(plain.ok()) << plain.error().message;

  DrawParams p;
  p.view_proj = test::front_camera();
  p.light_dir = {0.0f, 0.0f, -1.0f};  // head-on: full diffuse
  MeshDraw draws[2];
  draws[0] = {mesh->vertices.vk(), mesh->indices.vk(), 6, 0.0f, glm::translate(glm::mat4(1.0f), {-0.55f, 0, 0}),
              material->get()};
  draws[1] = {mesh->vertices.vk(), mesh->indices.vk(), 6, 0.0f, glm::translate(glm::mat4(1.0f), {0.55f, 0, 0}),
              plain->get()};
  auto target = renderer_->create_target(kSize, kSize);
  ASSERT_TRUE(target.ok()) << target.error().message;
  ASSERT_TRUE(renderer_->draw(*target, draws, p).ok());
  auto img = renderer_->read_back(*target);
  ASSERT_TRUE(img.ok()) << img.error().message;
  ASSERT_TRUE(write_png(*img, test::output_path("textured_quads.png")).ok());
  // Find the left quad's extent on the middle row, then sample its quadrants.
  const uint32_t mid = kSize / 2;
  const auto bg = test::to_rgba8(p.clear_color);
  uint32_t x0 = 0, x1 = 0;
  for (uint32_t x = 0; x < mid; ++x)
    if (!near_color(img->pixel(x, mid), bg)) {
      if (!x0) x0 = x;
      x1 = x;
    }
  ASSERT_GT(x1, x0 + 8) << "left quad not found";
  const uint32_t qx = (x1 - x0) / 4, lx = x0 + qx, rx = x1 - qx;
  const uint32_t h = x1 - x0, ty = mid - h / 4, by = mid + h / 4;  // image rows: top is +y
  // uv v = 0 at the bottom of the quad: texel row 0 (red, green) is drawn at the bottom.
  EXPECT_TRUE(near_color(img->pixel(lx, by), {255, 0, 0, 255}, 3)) << "bottom left should be red";
  EXPECT_TRUE(near_color(img->pixel(rx, by), {0, 255, 0, 255}, 3)) << "bottom right should be green";
  EXPECT_TRUE(near_color(img->pixel(lx, ty), {0, 0, 255, 255}, 3)) << "top left should be blue";
  EXPECT_TRUE(near_color(img->pixel(rx, ty), {255, 255, 255, 255}, 3)) << "top right should be white";
  // The right quad: moved by its model matrix, shaded with the factor alone.
  const auto right = img->pixel(kSize - 1 - lx, mid);
  EXPECT_TRUE(near_color(right, {128, 128, 128, 255}, 3))
      << int(right[0]) << "," << int(right[1]) << "," << int(right[2]);
  // Flat normals (a glTF primitive without NORMAL) of this flat quad are its
  // vertex normals: the same image, also through a mirroring model matrix.
  draws[0].flat_normals = draws[1].flat_normals = true;
  draws[1].model = glm::scale(draws[1].model, {-1.0f, 1.0f, 1.0f});
  ASSERT_TRUE(renderer_->draw(*target, draws, p).ok());
  auto flat = renderer_->read_back(*target);
  ASSERT_TRUE(flat.ok()) << flat.error().message;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < flat->rgba.size(); ++i) differ += std::abs(int(flat->rgba[i]) - int(img->rgba[i])) > 2;
  EXPECT_EQ(differ, 0u) << "flat normals shade the quad differently";
  // Vertex normals through the mirroring matrix: its front faces stay front faces.
  draws[0].flat_normals = draws[1].flat_normals = false;
  ASSERT_TRUE(renderer_->draw(*target, draws, p).ok());
  auto mirrored = renderer_->read_back(*target);
  ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
  differ = 0;
  for (std::size_t i = 0; i < mirrored->rgba.size(); ++i)
    differ += std::abs(int(mirrored->rgba[i]) - int(img->rgba[i])) > 2;
  EXPECT_EQ(differ, 0u) << "a mirroring model matrix turned the lit side away";
  // COLOR_0 multiplies the base colour: a vertex colour of (1, 0.5, 0.25) on
  // the factor-only quad.
  std::vector<MeshVertex> tinted = v;
  for (MeshVertex& mv : tinted) mv.color = {1.0f, 0.5f, 0.25f, 1.0f};
  auto tinted_mesh = upload_mesh(*device_, tinted, idx);
  ASSERT_TRUE(tinted_mesh.ok()) << tinted_mesh.error().message;
  draws[1].vertices = tinted_mesh->vertices.vk();
  draws[1].indices = tinted_mesh->indices.vk();
  ASSERT_TRUE(renderer_->draw(*target, draws, p).ok());
  auto colored = renderer_->read_back(*target);
  ASSERT_TRUE(colored.ok()) << colored.error().message;
  const auto c = colored->pixel(kSize - 1 - lx, mid);
  EXPECT_TRUE(near_color(c, {128, 64, 32, 255}, 3)) << int(c[0]) << "," << int(c[1]) << "," << int(c[2]);
}


// glTF materials: a KTX2 base-color image (not decodable here) gives one
// warning and the factor alone; a PNG image is decoded and textures.
TEST_F(RenderTest, SceneMaterialsFallBackToTheFactorForKtx2) {
  CpuImage png;
  png.width = png.height = 4;
  png.rgba.assign(4 * 4 * 4, 200);
  const std::string png_path = test::output_path("material_source.png");
  ASSERT_TRUE(write_png(png, png_path).ok());
  std::ifstream f(png_path, std::ios::binary);
  const std::vector<uint8_t> png_bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  SceneGraph g;
  ImageInfo ktx;
  ktx.uri = "x.ktx2";
  ktx.mime_type = "image/ktx2";
  ktx.bytes = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n', 0, 0, 0, 0};
  ImageInfo good;
  good.bytes = png_bytes;
  g.images = {ktx, good};
  MaterialInfo a, b, c;
  a.base_color.image = 0;  // KTX2
  a.base_color_factor[0] = 0.2f, a.base_color_factor[1] = 0.4f, a.base_color_factor[2] = 0.8f;
  b.base_color.image = 0;  // the same image: no second warning
  c.base_color.image = 1;  // PNG
  g.materials = {a, b, c};
  std::vector<std::string> warnings;
  auto mats = create_scene_materials(*renderer_, g, "scene.gltf", [&](const std::string& w) { warnings.push_back(w); });
  ASSERT_TRUE(mats.ok()) << mats.error().message;
  ASSERT_EQ(mats->size(), 3u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("scene.gltf: images[0] (x.ktx2)"), std::string::npos) << warnings[0];
  EXPECT_FALSE((*mats)[0]->textured());
  EXPECT_FLOAT_EQ((*mats)[0]->base_color_factor().b, 0.8f);
  EXPECT_FALSE((*mats)[1]->textured());
  EXPECT_TRUE((*mats)[2]->textured());
}

}  // namespace
}  // namespace rtm::engine
