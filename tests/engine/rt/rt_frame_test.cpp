// Offscreen frames of RT mesh instances on lavapipe (validation on, zero
// messages): golden images (Filament renderdiff style: tolerance, actual and
// diff written on failure, tests/golden/accept.sh accepts new ones) and the
// image-space crack test (docs/DESIGN.md "Tests").
#include <gtest/gtest.h>

#include <ostream>

#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

#include "engine/rt/rt_mesh_instance.h"
#include "engine/render/materials.h"
#include "rt_scene.h"

namespace rtm::engine {
namespace {

constexpr glm::vec4 kMagenta{1.0f, 0.0f, 1.0f, 1.0f};

using test::baked_primitive;

class RtFrameTest : public test::ValidatedTest {
 protected:
  void release() override {
    target_.reset();
    instance_.reset();
  }
  void make(const std::string& mesh, uint32_t size, IndexUpload upload = IndexUpload::automatic) {
    auto prim = baked_primitive(mesh);
    ASSERT_TRUE(prim.ok()) << prim.error().message;
    make(std::move(prim).value(), size, upload);
  }
  /// A camera on the instance from `from`, over a pure magenta background
  /// (kMagenta), so that a crack shows as a background pixel.
  DrawParams magenta_view(glm::vec3 from) const {
    DrawParams p;
    p.view_proj = test::fit_camera(instance_->center(), instance_->radius(), from);
    p.clear_color = kMagenta;
    return p;
  }
  void make(AssetPrimitive prim, uint32_t size, IndexUpload upload = IndexUpload::automatic) {
    RtMeshInstanceCreateInfo info;
    info.index_upload = upload;
    auto inst = RtMeshInstance::create(*device_, std::move(prim), info);
    ASSERT_TRUE(inst.ok()) << inst.error().message;
    instance_ = std::move(inst).value();
    auto t = renderer_->create_target(size, size);
    ASSERT_TRUE(t.ok()) << t.error().message;
    target_ = std::make_unique<OffscreenTarget>(std::move(t).value());
  }
  CpuImage render(const Selection& sel, const DrawParams& p) {
    const uint64_t id = instance_->post(sel);
    EXPECT_TRUE(instance_->wait_shown(id).ok());
    auto drawn = draw_instance(*renderer_, *target_, *instance_, p);
    EXPECT_TRUE(drawn.ok()) << drawn.error().message;
    auto img = renderer_->read_back(*target_);
    EXPECT_TRUE(img.ok()) << img.error().message;
    return img.ok() ? std::move(img).value() : CpuImage{};
  }
  std::unique_ptr<RtMeshInstance> instance_;
  std::unique_ptr<OffscreenTarget> target_;
};

// ---------------------------------------------------------------- golden

struct GoldenCase {
  const char* name;
  const char* mesh;
  float level;
  bool charts, wireframe;
  glm::vec3 from;
  /// Staging forces the device-local index buffers filled by a transfer
  /// (what a discrete GPU gets); `golden` then names the direct case's image.
  IndexUpload upload = IndexUpload::automatic;
  const char* golden = nullptr;
  bool textured = false;  ///< draw with the asset's material (base-color texture)
};

[[maybe_unused]] void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

// Per-channel tolerance and the largest fraction of pixels beyond it.
constexpr int kChannelTolerance = 24;
constexpr double kMaxDifferingFraction = 0.005;

std::string golden_out(const std::string& file) {
  std::filesystem::create_directories(test::output_path("golden"));
  return test::output_path("golden/" + file);
}

class GoldenTest : public RtFrameTest, public ::testing::WithParamInterface<GoldenCase> {};

TEST_P(GoldenTest, MatchesGolden) {
  const GoldenCase& c = GetParam();
  ASSERT_NO_FATAL_FAILURE(make(c.mesh, 256, c.upload));
  if (c.upload == IndexUpload::staging) {
    ASSERT_TRUE(instance_->staged());
  } else {
    ASSERT_FALSE(instance_->staged()) << "lavapipe's host-visible memory is device-local: direct writes";
  }
  std::vector<std::unique_ptr<Material>> materials;
  if (c.textured) {
    auto asset = test::baked_asset(c.mesh);
    ASSERT_TRUE(asset.ok()) << asset.error().message;
    std::vector<std::string> warnings;
    auto m = create_scene_materials(*renderer_, asset->graph, c.mesh, [&](const std::string& w) { warnings.push_back(w); });
    ASSERT_TRUE(m.ok()) << m.error().message;
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    materials = std::move(m).value();
    const int mi = asset->primitives.front().source.material;
    ASSERT_TRUE(mi >= 0 && std::size_t(mi) < materials.size());
    ASSERT_TRUE(materials[std::size_t(mi)]->textured());
    instance_->set_material(materials[std::size_t(mi)].get());
  }
  DrawParams p;
  p.view_proj = test::fit_camera(instance_->center(), instance_->radius(), c.from);
  p.chart_colors = c.charts;
  p.wireframe = c.wireframe;
  if (c.wireframe && !renderer_->wireframe_supported()) GTEST_SKIP() << "no fillModeNonSolid";
  const CpuImage actual = render({c.level, 0.0f}, p);
  ASSERT_FALSE(actual.rgba.empty());
  // Always written, so tests/golden/accept.sh can take it.
  const std::string actual_path = golden_out(std::string(c.name) + ".actual.png");
  ASSERT_TRUE(write_png(actual, actual_path).ok());

  const std::string golden_path = std::string(RTMESH_GOLDEN_DIR) + "/" + (c.golden ? c.golden : c.name) + ".png";
  auto golden = read_png(golden_path);
  ASSERT_TRUE(golden.ok()) << golden.error().message << "\n  actual: " << actual_path
                           << "\n  accept with tests/golden/accept.sh after checking it";
  ASSERT_EQ(golden->width, actual.width);
  ASSERT_EQ(golden->height, actual.height);
  CpuImage diff{actual.width, actual.height, std::vector<uint8_t>(actual.rgba.size(), 255)};
  std::size_t differing = 0;
  for (std::size_t i = 0; i < actual.rgba.size(); i += 4) {
    int worst = 0;
    for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(int(actual.rgba[i + k]) - int(golden->rgba[i + k])));
    const bool bad = worst > kChannelTolerance;
    differing += bad;
    // Diff image: red where beyond tolerance, grey scaled difference elsewhere.
    const uint8_t g = static_cast<uint8_t>(255 - std::min(255, worst * 4));
    diff.rgba[i] = bad ? 255 : g;
    diff.rgba[i + 1] = bad ? 0 : g;
    diff.rgba[i + 2] = bad ? 0 : g;
  }
  const double fraction = double(differing) / double(actual.width * actual.height);
  if (fraction > kMaxDifferingFraction) {
    const std::string diff_path = golden_out(std::string(c.name) + ".diff.png");
    (void)write_png(diff, diff_path);
    FAIL() << c.name << ": " << differing << " pixels (" << fraction * 100 << " %) differ by more than "
           << kChannelTolerance << "\n  actual: " << actual_path << "\n  diff:   " << diff_path
           << "\n  golden: " << golden_path;
  }
}

INSTANTIATE_TEST_SUITE_P(Frames, GoldenTest,
                         ::testing::Values(GoldenCase{"bunny_full_lit", "bunny.obj", 1.0f, false, false, {0.2f, 0.15f, 1.0f}},
                                           GoldenCase{"spot_l030_charts_wire", "spot.obj", 0.3f, true, true, {1.0f, 0.3f, 0.6f}},
                                           GoldenCase{"armadillo_l050_wire", "armadillo.obj", 0.5f, false, true, {0.0f, 0.1f, 1.0f}},
                                           GoldenCase{"spot_l030_charts_wire_staged", "spot.obj", 0.3f, true, true, {1.0f, 0.3f, 0.6f},
                                                      IndexUpload::staging, "spot_l030_charts_wire"},
                                           GoldenCase{"armadillo_l050_wire_staged", "armadillo.obj", 0.5f, false, true, {0.0f, 0.1f, 1.0f},
                                                      IndexUpload::staging, "armadillo_l050_wire"},
                                           GoldenCase{"fox_textured_full", "Fox.glb", 1.0f, false, false, {1.0f, 0.3f, 0.6f},
                                                      IndexUpload::automatic, nullptr, true},
                                           GoldenCase{"fox_textured_l030", "Fox.glb", 0.3f, false, false, {1.0f, 0.3f, 0.6f},
                                                      IndexUpload::automatic, nullptr, true}),
                         [](const auto& info) { return std::string(info.param.name); });

// Untrusted connectivity (issue 17): chart 0's vertices shuffled after the
// bake. The instance draws the stored full-detail triangles at every level,
// says so once, and the frame is the full-detail one (no hole, no spike).
TEST_F(RtFrameTest, TamperedChartsDrawTheStoredTriangles) {
  auto prim = baked_primitive("spot.obj");
  ASSERT_TRUE(prim.ok()) << prim.error().message;
  AssetPrimitive tampered = *prim;
  std::reverse(tampered.baked.charts[0].vertices.begin(), tampered.baked.charts[0].vertices.end());
  std::vector<std::string> logged;
  std::mutex log_mutex;
  RtMeshInstanceCreateInfo info;
  info.initial = {0.3f, 0.0f};
  info.log = [&](const std::string& m) {
    std::lock_guard lock(log_mutex);
    logged.push_back(m);
  };
  auto inst = RtMeshInstance::create(*device_, std::move(tampered), info);
  ASSERT_TRUE(inst.ok()) << inst.error().message;
  instance_ = std::move(inst).value();
  auto t = renderer_->create_target(256, 256);
  ASSERT_TRUE(t.ok());
  target_ = std::make_unique<OffscreenTarget>(std::move(t).value());
  const DrawParams p = magenta_view({1.0f, 0.3f, 0.6f});
  const CpuImage img = render({0.3f, 0.0f}, p);
  ASSERT_TRUE(write_png(img, test::output_path("tamper_fallback.png")).ok());
  EXPECT_TRUE(instance_->stats().fallback);
  EXPECT_NE(instance_->stats().fallback_reason.find("chart 0"), std::string::npos) << instance_->stats().fallback_reason;
  EXPECT_EQ(instance_->shown().index_count, 3 * instance_->primitive().source.mesh.triangles.size());
  render({0.1f, 0.0f}, p);  // another level: still the stored triangles, no second report
  EXPECT_EQ(instance_->shown().index_count, 3 * instance_->primitive().source.mesh.triangles.size());
  std::lock_guard lock(log_mutex);
  EXPECT_EQ(logged.size(), 1u);
  // The same view of the untampered asset at full detail: the same picture.
  ASSERT_NO_FATAL_FAILURE(make("spot.obj", 256));
  const CpuImage full = render({1.0f, 0.0f}, p);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < img.rgba.size(); ++i) differ += std::abs(int(img.rgba[i]) - int(full.rgba[i])) > 2;
  EXPECT_EQ(differ, 0u) << "the fallback frame is not the full-detail frame";
}

// Staged index upload (device-local buffers filled by a transfer) over many
// swaps: every frame is the image the direct path draws, validation clean.
TEST_F(RtFrameTest, StagedUploadDrawsWhatDirectWritesDraw) {
  ASSERT_NO_FATAL_FAILURE(make("spot.obj", 128, IndexUpload::staging));
  ASSERT_TRUE(instance_->staged());
  std::unique_ptr<RtMeshInstance> staged = std::move(instance_);
  ASSERT_NO_FATAL_FAILURE(make("spot.obj", 128, IndexUpload::direct));
  ASSERT_FALSE(instance_->staged());
  std::unique_ptr<RtMeshInstance> direct = std::move(instance_);
  const DrawParams p = [&] {
    DrawParams d;
    d.view_proj = test::fit_camera(direct->center(), direct->radius(), {1.0f, 0.3f, 0.6f});
    d.chart_colors = true;
    return d;
  }();
  auto shot = [&](RtMeshInstance& inst, float level) {
    EXPECT_TRUE(inst.wait_shown(inst.post({level, 0.0f})).ok());
    auto drawn = draw_instance(*renderer_, *target_, inst, p);
    EXPECT_TRUE(drawn.ok());
    auto img = renderer_->read_back(*target_);
    EXPECT_TRUE(img.ok());
    return img.ok() ? img->rgba : std::vector<uint8_t>{};
  };
  for (int k = 0; k < 40; ++k) {
    const float level = 0.05f + 0.95f * float((k * 7) % 20) / 19.0f;
    ASSERT_EQ(shot(*staged, level), shot(*direct, level)) << "level " << level;
  }
  staged.reset();
  direct.reset();
}

// ---------------------------------------------------------------- cracks

struct CrackCase {
  const char* mesh;
  const char* view;
  glm::vec3 from;
};

// Readable parameter names in gtest and ctest output.
[[maybe_unused]] void PrintTo(const CrackCase& c, std::ostream* os) { *os << c.mesh << " " << c.view; }

class CrackTest : public RtFrameTest, public ::testing::WithParamInterface<CrackCase> {
 protected:
  /// The instance of the case's mesh, and a camera on it over magenta.
  DrawParams setup(const CrackCase& c) {
    make(c.mesh, 256);
    if (HasFatalFailure()) return {};  // no instance; the caller checks too
    return magenta_view(c.from);
  }
};

// A closed mesh on a pure magenta background (back-face culling off, both
// sides shaded, so a pixel is background only where the view passes through
// the surface): no background pixel inside its silhouette at 6 LOD levels and
// 5 morph t. "Inside" is the full-detail (L = 1) silhouette eroded by 2 px
// intersected with the level's own outer silhouette (its mask with enclosed
// holes filled): a coarse level's contour moves by more than 2 px at 256 px
// (chords cut across curved contours), which is not a crack, while a crack
// is a background pixel enclosed by the surface. Background that is
// enclosed at L = 1 too (a gap between legs) is outside the L = 1 mask.
// Index-space watertightness is checked exactly in rt_mesh_instance_test.
TEST_P(CrackTest, NoBackgroundInsideTheSilhouette) {
  const CrackCase& c = GetParam();
  DrawParams p = setup(c);
  if (HasFatalFailure()) return;
  const auto bg = test::to_rgba8(kMagenta);
  const CpuImage full = render({1.0f, 0.0f}, p);
  const test::Mask full_inside = test::erode(test::not_color(full, bg), 2);
  ASSERT_GT(full_inside.count(), 5000u) << "silhouette too small";

  struct Step {
    float level, t;
  };
  std::vector<Step> steps;
  for (float l : {0.05f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f}) steps.push_back({l, 0.0f});
  for (float t : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) steps.push_back({0.3f, t});
  for (const Step& s : steps) {
    const CpuImage img = render({s.level, s.t}, p);
    ASSERT_FALSE(img.rgba.empty());
    const test::Mask mesh = test::not_color(img, bg);
    const test::Mask inside = full_inside & test::fill_holes(mesh);
    std::size_t holes = 0;
    int hx = -1, hy = -1;
    for (uint32_t y = 0; y < img.height; ++y)
      for (uint32_t x = 0; x < img.width; ++x)
        if (inside.at(int(x), int(y)) && !mesh.at(int(x), int(y)) && holes++ == 0) hx = int(x), hy = int(y);
    // The level's silhouette stays close to the full one (sanity: it is drawn).
    const double kept_area = double(inside.count()) / double(full_inside.count());
    EXPECT_GT(kept_area, 0.2) << "level " << s.level << ": the level's silhouette lost most of the area";
    char name[128];
    std::snprintf(name, sizeof name, "crack_%s_%s_l%03d_t%03d.png", c.mesh, c.view, int(s.level * 100),
                  int(s.t * 100));
    if (holes > 0 || s.level == 0.05f) {
      ASSERT_TRUE(write_png(img, test::output_path(name)).ok());
    }
    EXPECT_EQ(holes, 0u) << c.mesh << " " << c.view << " level " << s.level << " t " << s.t << ": " << holes
                         << " background pixels inside the silhouette, first at (" << hx << "," << hy << "); see "
                         << test::output_path(name);
    EXPECT_EQ(instance_->shown().selection.morph_t, s.t);
  }
}

// Diagnostic, not a requirement: with back faces drawn in the background
// color, pixels inside the silhouette that show a back face are folds (the
// 2D regular triangulation of a coarse kept set can flip triangles in 3D on
// a distorted chart). Reported per level; asserted only at L = 1.
TEST_P(CrackTest, BackFacingFoldsPerLevel) {
  const CrackCase& c = GetParam();
  DrawParams p = setup(c);
  if (HasFatalFailure()) return;
  const auto bg = test::to_rgba8(kMagenta);
  p.back_face_color = kMagenta;
  std::string report;
  for (float l : {0.05f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f}) {
    const CpuImage img = render({l, 0.0f}, p);
    p.back_face_color = glm::vec4(0.0f);
    const CpuImage shaded = render({l, 0.0f}, p);
    p.back_face_color = kMagenta;
    const test::Mask inside = test::erode(test::not_color(shaded, bg), 2);
    std::size_t back = 0;
    for (uint32_t y = 0; y < img.height; ++y)
      for (uint32_t x = 0; x < img.width; ++x) back += inside.at(int(x), int(y)) && test::near_color(img.pixel(x, y), bg, 2);
    report += " L" + std::to_string(l).substr(0, 4) + ":" + std::to_string(back);
    if (l == 1.0f) {
      EXPECT_EQ(back, 0u) << "full detail must be consistently oriented";
    }
  }
  std::printf("back-facing pixels inside the silhouette (%s %s):%s\n", c.mesh, c.view, report.c_str());
}

INSTANTIATE_TEST_SUITE_P(Closed, CrackTest,
                         ::testing::Values(CrackCase{"spot.obj", "front", {0.4f, 0.2f, 1.0f}},
                                           CrackCase{"spot.obj", "back", {-0.4f, -0.2f, -1.0f}},
                                           CrackCase{"bunny.obj", "front", {0.0f, 0.2f, 1.0f}},
                                           CrackCase{"bunny.obj", "back", {0.0f, -0.2f, -1.0f}}),
                         [](const auto& info) {
                           std::string n = std::string(info.param.mesh) + "_" + info.param.view;
                           for (char& ch : n)
                             if (ch == '.') ch = '_';
                           return n;
                         });

// ---------------------------------------------------------------- morph cracks

// A morph asset (spot -> bunny, committed pairs) drawn through the instance
// at 5 morph t: the published indices form a closed 2-manifold (every edge in
// exactly two triangles), and no background pixel shows inside the
// silhouette (its holes filled, eroded by 2 px: no reference frame exists at
// an intermediate t). The vertex shader draws the positions at the t the
// shown connectivity was built for.
class MorphCrackTest : public RtFrameTest, public ::testing::WithParamInterface<CrackCase> {};

TEST_P(MorphCrackTest, NoCracksAtFiveT) {
  const CrackCase& c = GetParam();
  auto prim = test::morph_primitive("spot.obj", "bunny.obj", "spot_bunny.pairs.json");
  ASSERT_TRUE(prim.ok()) << prim.error().message;
  ASSERT_NO_FATAL_FAILURE(make(std::move(prim).value(), 256));
  const DrawParams p = magenta_view(c.from);
  const auto bg = test::to_rgba8(kMagenta);
  for (float t : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
    const CpuImage img = render({1.0f, t}, p);
    ASSERT_FALSE(img.rgba.empty());
    EXPECT_EQ(instance_->shown().selection.morph_t, t);
    // Index space: closed 2-manifold.
    const auto idx = instance_->shown().host_indices.subspan(0, instance_->shown().index_count);
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = idx[i + std::size_t(k)], b = idx[i + std::size_t((k + 1) % 3)];
        ++edges[{std::min(a, b), std::max(a, b)}];
      }
    std::size_t bad = 0;
    for (const auto& [e, n] : edges) bad += n != 2;
    EXPECT_EQ(bad, 0u) << "t " << t << ": edges not in exactly two triangles";
    // Image space.
    const test::Mask mesh = test::not_color(img, bg);
    const test::Mask inside = test::erode(test::fill_holes(mesh), 2);
    ASSERT_GT(inside.count(), 3000u) << "silhouette too small at t " << t;
    std::size_t holes = 0;
    for (uint32_t y = 0; y < img.height; ++y)
      for (uint32_t x = 0; x < img.width; ++x) holes += inside.at(int(x), int(y)) && !mesh.at(int(x), int(y));
    char name[128];
    std::snprintf(name, sizeof name, "morph_crack_%s_t%03d.png", c.view, int(t * 100));
    if (holes > 0 || t == 0.5f) {
      ASSERT_TRUE(write_png(img, test::output_path(name)).ok());
    }
    EXPECT_EQ(holes, 0u) << "t " << t << ": background pixels inside the silhouette; see " << test::output_path(name);
  }
}

INSTANTIATE_TEST_SUITE_P(SpotToBunny, MorphCrackTest,
                         ::testing::Values(CrackCase{"spot_bunny", "front", {0.4f, 0.2f, 1.0f}},
                                           CrackCase{"spot_bunny", "back", {-0.4f, -0.2f, -1.0f}}),
                         [](const auto& info) { return std::string(info.param.view); });

}  // namespace
}  // namespace rtm::engine
