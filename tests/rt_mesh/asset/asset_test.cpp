// Mesh input (.obj/.gltf/.glb) and the baked asset format (docs/DESIGN.md "Asset
// format"): the test meshes load with the counts of MANIFEST.tsv, baked
// assets round-trip bit for bit through .gltf and .glb, and malformed or
// hostile files are rejected with an error that names the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "rt_mesh/asset/gltf.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

fs::path data(const std::string& name) { return fs::path(RTMESH_DATA_DIR) / name; }

/// A fresh folder under the system temp directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("rtmesh_asset_test_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

std::size_t welded_count(const rtm::SourcePrimitive& p) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.weld.size(); ++i) n += p.weld[i] == i;
  return n;
}

void expect_weld_valid(const rtm::SourcePrimitive& p) {
  ASSERT_EQ(p.weld.size(), p.mesh.positions.size());
  for (std::size_t i = 0; i < p.weld.size(); ++i) {
    const std::uint32_t r = p.weld[i];
    ASSERT_LE(r, i);
    ASSERT_EQ(p.weld[r], r);
    const rtm::Vec3 &a = p.mesh.positions[i], &b = p.mesh.positions[r];
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z);
  }
}

std::string err(const rtm::Status& s) { return s.ok() ? std::string("ok") : s.error().message; }
template <class T>
std::string err(const rtm::Result<T>& r) {
  return r.ok() ? std::string("ok") : r.error().message;
}

// ---------------------------------------------------------------------------
// Synthetic baked data

/// The unit square, two triangles.
rtm::SourceScene square_scene() {
  rtm::SourcePrimitive p;
  p.name = "square";
  p.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  p.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  p.weld = {0, 1, 2, 3};
  rtm::SourceScene s;
  s.primitives.push_back(p);
  return s;
}

/// One chart, values chosen to exercise float bits (denormal, negative zero).
rtm::BakedMesh square_baked() {
  rtm::BakedChart c;
  c.vertices = {0, 1, 2, 3};
  c.uv = {1.0f, 0.0f, 0.0f, 1.0f, -1.0f, -0.0f, 1e-40f, -1.0f};
  c.weights = {0.25f, -1.5f, 3.0e-8f, 1.0f / 3.0f};
  c.boundary = {0, 1, 2, 3};
  c.method = "lift";
  rtm::BakedMesh b;
  b.charts.push_back(c);
  b.corners = {0, 2};
  b.face_chart = {0, 0};
  return b;
}

/// A fake bake of any mesh: `n` charts by triangle index, chart vertices the
/// charts' (attribute) vertices, pseudo-random uv and weights.
rtm::BakedMesh fake_bake(const rtm::Mesh& mesh, std::size_t n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  rtm::BakedMesh b;
  b.charts.resize(n);
  std::vector<std::set<std::uint32_t>> verts(n);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto c = std::uint32_t(f % n);
    b.face_chart.push_back(c);
    verts[c].insert(mesh.triangles[f].begin(), mesh.triangles[f].end());
  }
  for (std::size_t c = 0; c < n; ++c) {
    rtm::BakedChart& ch = b.charts[c];
    ch.vertices.assign(verts[c].begin(), verts[c].end());
    // The structure load_asset checks: the first (up to) 5 vertices a
    // counter-clockwise boundary loop on the unit circle, the rest inside.
    const std::size_t m = std::min<std::size_t>(ch.vertices.size(), 5);
    for (std::size_t k = 0; k < ch.vertices.size(); ++k) {
      if (k < m) {
        const double a = 2.0 * 3.14159265358979323846 * double(k) / double(m);
        ch.uv.push_back(float(std::cos(a)));
        ch.uv.push_back(float(std::sin(a)));
      } else {
        ch.uv.push_back(0.6f * u(rng));
        ch.uv.push_back(0.6f * u(rng));
      }
      ch.weights.push_back(u(rng));
    }
    for (std::uint32_t k = 0; k < m; ++k) ch.boundary.push_back(k);
    ch.method = c % 2 ? "lp" : "lift";
  }
  b.corners = {b.charts[0].vertices[0], b.charts[0].vertices[1]};
  return b;
}

std::vector<rtm::BakedMesh> fake_bake(const rtm::SourceScene& s) {
  std::vector<rtm::BakedMesh> out;
  for (const auto& p : s.primitives) out.push_back(fake_bake(p.mesh, p.mesh.triangles.size() > 3 ? 3 : 1));
  return out;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

void expect_same_baked(const rtm::BakedMesh& a, const rtm::BakedMesh& b) {
  ASSERT_EQ(a.charts.size(), b.charts.size());
  for (std::size_t c = 0; c < a.charts.size(); ++c) {
    EXPECT_EQ(a.charts[c].vertices, b.charts[c].vertices) << "chart " << c;
    EXPECT_TRUE(same_bits(a.charts[c].uv, b.charts[c].uv)) << "chart " << c;
    EXPECT_TRUE(same_bits(a.charts[c].weights, b.charts[c].weights)) << "chart " << c;
    EXPECT_EQ(a.charts[c].boundary, b.charts[c].boundary) << "chart " << c;
    EXPECT_EQ(a.charts[c].method, b.charts[c].method) << "chart " << c;
  }
  EXPECT_EQ(a.corners, b.corners);
  EXPECT_EQ(a.face_chart, b.face_chart);
}

/// Positions are stored as float32: compare with the float-rounded source.
void expect_same_geometry(const rtm::Mesh& src, const rtm::Mesh& got) {
  ASSERT_EQ(src.positions.size(), got.positions.size());
  for (std::size_t i = 0; i < src.positions.size(); ++i) {
    EXPECT_EQ(double(float(src.positions[i].x)), got.positions[i].x) << i;
    EXPECT_EQ(double(float(src.positions[i].y)), got.positions[i].y) << i;
    EXPECT_EQ(double(float(src.positions[i].z)), got.positions[i].z) << i;
  }
  EXPECT_EQ(src.triangles, got.triangles);
}

/// No temporary ("<name>.tmp.<pid>.<n>") of an atomic write is left in `dir`.
::testing::AssertionResult no_temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos)
      return ::testing::AssertionFailure() << e.path() << " left behind";
  return ::testing::AssertionSuccess();
}

void round_trip(const rtm::SourceScene& scene, const std::vector<rtm::BakedMesh>& baked, const fs::path& out) {
  const rtm::Status written = rtm::write_asset(scene, baked, out);
  ASSERT_TRUE(written.ok()) << err(written);
  EXPECT_TRUE(no_temporaries(out.parent_path()));
  auto asset = rtm::load_asset(out);
  ASSERT_TRUE(asset.ok()) << err(asset);
  ASSERT_EQ(asset->primitives.size(), scene.primitives.size());
  for (std::size_t i = 0; i < baked.size(); ++i) {
    SCOPED_TRACE(out.filename().string() + " primitive " + std::to_string(i));
    expect_same_geometry(scene.primitives[i].mesh, asset->primitives[i].source.mesh);
    EXPECT_EQ(scene.primitives[i].weld.size(), asset->primitives[i].source.weld.size());
    expect_same_baked(baked[i], asset->primitives[i].baked);
  }
  // The baked file is itself a valid source.
  auto again = rtm::load_source(out);
  ASSERT_TRUE(again.ok()) << err(again);
  EXPECT_EQ(again->primitives.size(), scene.primitives.size());
}

// ---------------------------------------------------------------------------
// Hand-made glTF files

std::string base64(const std::vector<unsigned char>& d) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < d.size(); i += 3) {
    unsigned v = unsigned(d[i]) << 16;
    if (i + 1 < d.size()) v |= unsigned(d[i + 1]) << 8;
    if (i + 2 < d.size()) v |= unsigned(d[i + 2]);
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += i + 1 < d.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < d.size() ? t[v & 63] : '=';
  }
  return out;
}

/// A one-triangle-list glTF: positions (float VEC3) then uint16 indices.
struct TinyGltf {
  std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  std::vector<std::uint16_t> indices = {0, 1, 2, 1, 3, 2};
  std::vector<unsigned char> bytes() const {
    std::vector<unsigned char> b(positions.size() * 4 + indices.size() * 2);
    std::memcpy(b.data(), positions.data(), positions.size() * 4);
    std::memcpy(b.data() + positions.size() * 4, indices.data(), indices.size() * 2);
    return b;
  }
  json doc(const std::string& uri = "") const {
    const auto b = bytes();
    json j;
    j["asset"] = {{"version", "2.0"}};
    j["buffers"] = json::array(
        {{{"byteLength", b.size()}, {"uri", uri.empty() ? "data:application/octet-stream;base64," + base64(b) : uri}}});
    j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positions.size() * 4}},
                                    {{"buffer", 0}, {"byteOffset", positions.size() * 4}, {"byteLength", indices.size() * 2}}});
    j["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", positions.size() / 3},
                                   {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
                                  {{"bufferView", 1}, {"componentType", 5123}, {"count", indices.size()},
                                   {"type", "SCALAR"}}});
    j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}})}}});
    return j;
  }
};

// ---------------------------------------------------------------------------
// Loading the test meshes

TEST(AssetSource, TorusKnot) {
  auto s = rtm::load_source(data("torusknot.gltf"));
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 1u);
  const auto& p = s->primitives[0];
  EXPECT_EQ(p.mesh.positions.size(), 1573u);
  EXPECT_EQ(p.mesh.triangles.size(), 2880u);
  EXPECT_EQ(welded_count(p), 1440u);
  EXPECT_EQ(p.gltf_mesh, 0);
  EXPECT_EQ(p.gltf_primitive, 0);
  EXPECT_NE(s->document, nullptr);
  expect_weld_valid(p);
  // welded_mesh: same positions, triangles over representatives only.
  const rtm::Mesh w = rtm::welded_mesh(p);
  EXPECT_EQ(w.positions.size(), p.mesh.positions.size());
  ASSERT_EQ(w.triangles.size(), p.mesh.triangles.size());
  std::set<std::uint32_t> used;
  for (std::size_t t = 0; t < w.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(w.triangles[t][k], p.weld[p.mesh.triangles[t][k]]);
      used.insert(w.triangles[t][k]);
    }
  EXPECT_EQ(used.size(), 1440u);
}

TEST(AssetSource, FoxNonIndexed) {
  auto s = rtm::load_source(data("Fox.glb"));
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 1u);
  EXPECT_EQ(s->primitives[0].mesh.positions.size(), 1728u);
  EXPECT_EQ(s->primitives[0].mesh.triangles.size(), 576u);
  EXPECT_EQ(welded_count(s->primitives[0]), 290u);
  EXPECT_EQ(s->primitives[0].mesh.triangles[1], (rtm::Tri{3, 4, 5}));
  expect_weld_valid(s->primitives[0]);
}

TEST(AssetSource, MorphStressTest) {
  auto s = rtm::load_source(data("MorphStressTest.gltf"));
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 2u);
  std::size_t v = 0, f = 0, w = 0;
  for (const auto& p : s->primitives) {
    v += p.mesh.positions.size();
    f += p.mesh.triangles.size();
    w += welded_count(p);
    expect_weld_valid(p);
  }
  EXPECT_EQ(v, 1528u);
  EXPECT_EQ(f, 2412u);
  EXPECT_EQ(w, 1224u);  // the two primitives share no position
  EXPECT_EQ(welded_count(s->primitives[0]), 8u);
}

TEST(AssetSource, CesiumMilkTruck) {
  auto s = rtm::load_source(data("CesiumMilkTruck.glb"));
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 4u);
  std::size_t v = 0, f = 0;
  for (const auto& p : s->primitives) {
    v += p.mesh.positions.size();
    f += p.mesh.triangles.size();
    expect_weld_valid(p);
  }
  EXPECT_EQ(v, 3995u);
  EXPECT_EQ(f, 2856u);
  EXPECT_EQ(s->primitives[0].name, "mesh 0 (Wheels) primitive 0");
  EXPECT_EQ(s->primitives[3].gltf_mesh, 1);
  EXPECT_EQ(s->primitives[3].gltf_primitive, 2);
  const std::vector<std::size_t> welded = {388, 920, 72, 192};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(welded_count(s->primitives[i]), welded[i]) << i;
}

TEST(AssetSource, BunnyObj) {
  auto s = rtm::load_source(data("bunny.obj"));
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 1u);
  EXPECT_EQ(s->primitives[0].name, "bunny.obj");
  EXPECT_EQ(s->primitives[0].mesh.positions.size(), 1839u);
  EXPECT_EQ(s->primitives[0].mesh.triangles.size(), 3674u);
  EXPECT_EQ(welded_count(s->primitives[0]), 1839u);
  EXPECT_EQ(s->primitives[0].gltf_mesh, -1);
  EXPECT_EQ(s->document, nullptr);
}

TEST(AssetSource, OtherModesSkippedWithNote) {
  TempDir dir;
  TinyGltf g;
  json j = g.doc();
  j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 1}});
  write_text(dir / "lines.gltf", j.dump());
  auto s = rtm::load_source(dir / "lines.gltf");
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 1u);
  EXPECT_EQ(s->primitives[0].mesh.triangles.size(), 2u);
  EXPECT_NE(std::find(s->notes.begin(), s->notes.end(), "mesh 0 primitive 1: mode LINES skipped"), s->notes.end());
}

TEST(AssetSource, ExternalBufferInsideTheFolder) {
  TempDir dir;
  TinyGltf g;
  write_bytes(dir / "tiny.bin", g.bytes());
  write_text(dir / "external.gltf", g.doc("tiny.bin").dump());
  auto s = rtm::load_source(dir / "external.gltf");
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_EQ(s->primitives.size(), 1u);
  EXPECT_EQ(s->primitives[0].mesh.positions.size(), 4u);
  // Written assets are self-contained: the output elsewhere needs no tiny.bin.
  fs::create_directories(dir / "out");
  const auto baked = fake_bake(*s);
  ASSERT_TRUE(rtm::write_asset(*s, baked, dir / "out" / "baked.gltf").ok());
  fs::remove(dir / "tiny.bin");
  auto a = rtm::load_asset(dir / "out" / "baked.gltf");
  EXPECT_TRUE(a.ok()) << err(a);
}

// ---------------------------------------------------------------------------
// Round trips

TEST(AssetRoundTrip, SquareGltfAndGlb) {
  TempDir dir;
  const rtm::SourceScene s = square_scene();
  const std::vector<rtm::BakedMesh> b = {square_baked()};
  round_trip(s, b, dir / "square.gltf");
  round_trip(s, b, dir / "square.glb");
  // The OBJ path builds POSITION (with min/max), NORMAL and UNSIGNED_INT indices.
  const json j = json::parse(read_bytes(dir / "square.gltf"));
  const json& prim = j["meshes"][0]["primitives"][0];
  EXPECT_TRUE(prim["attributes"].contains("NORMAL"));
  EXPECT_EQ(j["accessors"][prim["indices"].get<int>()]["componentType"], 5125);
  EXPECT_EQ(j["accessors"][prim["attributes"]["POSITION"].get<int>()]["max"], json::array({1.0, 1.0, 0.0}));
  EXPECT_EQ(prim["extras"]["rtmesh"]["version"], 1);
  EXPECT_EQ(prim["extras"]["rtmesh"]["chart_count"], 1);
  const auto glb = read_bytes(dir / "square.glb");
  ASSERT_GE(glb.size(), 4u);
  EXPECT_EQ(std::memcmp(glb.data(), "glTF", 4), 0);
}

TEST(AssetRoundTrip, ObjFile) {
  TempDir dir;
  write_text(dir / "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  auto s = rtm::load_source(dir / "quad.obj");
  ASSERT_TRUE(s.ok()) << err(s);
  round_trip(*s, {square_baked()}, dir / "quad.gltf");
  round_trip(*s, {square_baked()}, dir / "quad.glb");
}

class AssetRoundTripShared : public ::testing::TestWithParam<std::string> {};

TEST_P(AssetRoundTripShared, GltfAndGlb) {
  TempDir dir;
  auto s = rtm::load_source(data(GetParam()));
  ASSERT_TRUE(s.ok()) << err(s);
  const auto baked = fake_bake(*s);
  const std::string stem = fs::path(GetParam()).stem().string();
  round_trip(*s, baked, dir / (stem + "_baked.gltf"));
  round_trip(*s, baked, dir / (stem + "_baked.glb"));
}

INSTANTIATE_TEST_SUITE_P(Meshes, AssetRoundTripShared,
                         ::testing::Values("torusknot.gltf", "Fox.glb", "MorphStressTest.gltf", "CesiumMilkTruck.glb",
                                           "bunny.obj"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

TEST(AssetRoundTrip, KeepsDocumentContent) {
  TempDir dir;
  auto s = rtm::load_source(data("Fox.glb"));
  ASSERT_TRUE(s.ok()) << err(s);
  ASSERT_TRUE(rtm::write_asset(*s, fake_bake(*s), dir / "fox.gltf").ok());
  const json in = [&] {
    const auto b = read_bytes(data("Fox.glb"));
    std::uint32_t len;
    std::memcpy(&len, &b[12], 4);
    return json::parse(b.begin() + 20, b.begin() + 20 + len);
  }();
  const json out = json::parse(read_bytes(dir / "fox.gltf"));
  EXPECT_EQ(out["animations"].size(), in["animations"].size());
  EXPECT_EQ(out["skins"].size(), in["skins"].size());
  EXPECT_EQ(out["images"].size(), in["images"].size());
  EXPECT_EQ(out["buffers"].size(), in["buffers"].size() + 1);  // one new buffer
  const json& prim = out["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["attributes"]["TEXCOORD_0"], in["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]);
  // Fox has no NORMAL and keeps none: viewers (and the rtmesh renderer) draw it with flat normals.
  EXPECT_EQ(prim["attributes"].contains("NORMAL"), in["meshes"][0]["primitives"][0]["attributes"].contains("NORMAL"));
  EXPECT_EQ(prim["attributes"].size(), in["meshes"][0]["primitives"][0]["attributes"].size());
  for (const auto& b : out["buffers"]) EXPECT_EQ(b["uri"].get<std::string>().rfind("data:", 0), 0u);
}

TEST(AssetRoundTrip, GlbOutputHasOneBinaryChunk) {
  // Two buffers and a data: URI image in: one buffer (the BIN chunk) out, the
  // image moved into a buffer view with its bytes unchanged.
  TempDir dir;
  TinyGltf g;
  json j = g.doc();
  const std::vector<float> uv = {0, 0, 1, 0, 0, 1, 1, 1};
  std::vector<unsigned char> uv_bytes(uv.size() * 4);
  std::memcpy(uv_bytes.data(), uv.data(), uv_bytes.size());
  j["buffers"].push_back({{"byteLength", uv_bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(uv_bytes)}});
  j["bufferViews"].push_back({{"buffer", 1}, {"byteLength", uv_bytes.size()}});
  j["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}});
  j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2;
  const std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 1, 2, 3, 4, 5};
  j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png)}}});
  write_text(dir / "two.gltf", j.dump());
  auto s = rtm::load_source(dir / "two.gltf");
  ASSERT_TRUE(s.ok()) << err(s);
  const auto baked = fake_bake(*s);
  round_trip(*s, baked, dir / "two_baked.glb");
  round_trip(*s, baked, dir / "two_baked.gltf");

  const auto glb = read_bytes(dir / "two_baked.glb");
  std::uint32_t json_len;
  std::memcpy(&json_len, &glb[12], 4);
  const json out = json::parse(glb.begin() + 20, glb.begin() + 20 + json_len);
  ASSERT_EQ(out["buffers"].size(), 1u);
  EXPECT_FALSE(out["buffers"][0].contains("uri"));
  ASSERT_EQ(out["images"].size(), 1u);
  EXPECT_FALSE(out["images"][0].contains("uri"));
  EXPECT_EQ(out["images"][0]["mimeType"], "image/png");
  const json& view = out["bufferViews"][out["images"][0]["bufferView"].get<int>()];
  const std::size_t at = 20 + json_len + 8 + view.value("byteOffset", std::size_t(0));
  ASSERT_EQ(view["byteLength"], png.size());
  EXPECT_TRUE(std::equal(png.begin(), png.end(), glb.begin() + std::ptrdiff_t(at)));
  const json gltf = json::parse(read_bytes(dir / "two_baked.gltf"));
  EXPECT_EQ(gltf["images"][0]["uri"], "data:image/png;base64," + base64(png));
}

// ---------------------------------------------------------------------------
// Errors

void expect_error(const rtm::Status& s, const std::string& file, const std::string& part = "") {
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(file), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find(part), std::string::npos) << s.error().message;
  EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << s.error().message;
}
template <class T>
void expect_error(const rtm::Result<T>& r, const std::string& file, const std::string& part = "") {
  expect_error(r.ok() ? rtm::Status{} : rtm::Status{r.error()}, file, part);
}

TEST(AssetErrors, TruncatedGlb) {
  TempDir dir;
  auto b = read_bytes(data("Fox.glb"));
  for (std::size_t keep : {b.size() / 2, std::size_t(30), std::size_t(10), b.size() - 1}) {
    std::vector<unsigned char> t(b.begin(), b.begin() + std::ptrdiff_t(keep));
    write_bytes(dir / "Fox_truncated.glb", t);
    expect_error(rtm::load_source(dir / "Fox_truncated.glb"), "Fox_truncated.glb");
    expect_error(rtm::load_asset(dir / "Fox_truncated.glb"), "Fox_truncated.glb");
  }
  // A consistent header whose BIN chunk claims more than the file holds.
  std::vector<unsigned char> t = b;
  std::uint32_t json_len;
  std::memcpy(&json_len, &t[12], 4);
  const std::uint32_t huge = std::uint32_t(t.size());
  std::memcpy(&t[20 + json_len], &huge, 4);
  write_bytes(dir / "Fox_binchunk.glb", t);
  expect_error(rtm::load_source(dir / "Fox_binchunk.glb"), "Fox_binchunk.glb", "BIN chunk");
}

TEST(AssetErrors, IndexOutOfRange) {
  TempDir dir;
  TinyGltf g;
  g.indices = {0, 1, 2, 1, 7, 2};
  write_text(dir / "badindex.gltf", g.doc().dump());
  expect_error(rtm::load_source(dir / "badindex.gltf"), "badindex.gltf",
               "meshes[0].primitives[0]: indices accessors[1]: index 7 out of range (4 vertices)");
}

TEST(AssetErrors, AccessorOutsideItsView) {
  TempDir dir;
  TinyGltf g;
  json j = g.doc();
  j["accessors"][0]["count"] = 5;
  write_text(dir / "count.gltf", j.dump());
  expect_error(rtm::load_source(dir / "count.gltf"), "count.gltf", "POSITION accessors[0]: count 5 exceeds");
  j = g.doc();
  j["accessors"][0]["count"] = 4611686018427387904ull;  // overflows count * stride
  write_text(dir / "count.gltf", j.dump());
  expect_error(rtm::load_source(dir / "count.gltf"), "count.gltf", "exceeds");
  j = g.doc();
  j["bufferViews"][1]["byteLength"] = 100;
  write_text(dir / "view.gltf", j.dump());
  expect_error(rtm::load_source(dir / "view.gltf"), "view.gltf", "bufferViews[1]");
  j = g.doc();
  j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9;
  write_text(dir / "acc.gltf", j.dump());
  expect_error(rtm::load_source(dir / "acc.gltf"), "acc.gltf");
}

TEST(AssetErrors, PositionFormatAndValues) {
  TempDir dir;
  TinyGltf g;
  json j = g.doc();
  j["accessors"][0]["componentType"] = 5123;
  j["accessors"][0]["type"] = "VEC2";
  write_text(dir / "postype.gltf", j.dump());
  expect_error(rtm::load_source(dir / "postype.gltf"), "postype.gltf", "POSITION accessors[0]: componentType 5123");
  g.positions[4] = std::numeric_limits<float>::quiet_NaN();
  write_text(dir / "nan.gltf", g.doc().dump());
  expect_error(rtm::load_source(dir / "nan.gltf"), "nan.gltf", "vertex 1 is not finite");
}

TEST(AssetErrors, RefusedUris) {
  TempDir dir;
  TinyGltf g;
  fs::create_directories(dir / "sub");
  write_bytes(dir / "x.bin", g.bytes());  // exists, so only the check can stop it
  const std::string abs = (dir / "x.bin").string();
  for (const std::string& uri : std::vector<std::string>{"../x.bin", "%2e%2e/x.bin", "sub/../../x.bin", abs,
                                                          "file://" + abs, "http://example.com/x.bin"}) {
    write_text(dir / "sub" / "escape.gltf", g.doc(uri).dump());
    expect_error(rtm::load_source(dir / "sub" / "escape.gltf"), "escape.gltf", "refused");
  }
  // Images too.
  json j = g.doc();
  j["images"] = json::array({{{"uri", "../x.bin"}}});
  write_text(dir / "sub" / "image.gltf", j.dump());
  expect_error(rtm::load_source(dir / "sub" / "image.gltf"), "image.gltf", "images[0]");
}

TEST(AssetErrors, BufferLimitFromTheEnvironment) {
  ::setenv("RTMESH_MAX_BUFFER_BYTES", "1000", 1);
  const rtm::LoadLimits limits;  // the default reads the variable
  ::unsetenv("RTMESH_MAX_BUFFER_BYTES");
  EXPECT_EQ(limits.max_buffer_bytes, 1000u);
  expect_error(rtm::load_source(data("torusknot.gltf"), limits), "torusknot.gltf", "exceeds the limit 1000");
  ::setenv("RTMESH_MAX_BUFFER_BYTES", "lots", 1);
  EXPECT_EQ(rtm::LoadLimits{}.max_buffer_bytes, 1ull << 30) << "not a number: the library keeps its default";
  ::unsetenv("RTMESH_MAX_BUFFER_BYTES");
}

TEST(AssetErrors, BufferLimits) {
  expect_error(rtm::load_source(data("torusknot.gltf"), rtm::LoadLimits{1000}), "torusknot.gltf",
               "buffers[0]: byteLength 67616 exceeds the limit 1000");
  TempDir dir;
  TinyGltf g;
  json j = g.doc();
  j["buffers"][0]["byteLength"] = 1000;  // the data URI holds less
  write_text(dir / "short.gltf", j.dump());
  expect_error(rtm::load_source(dir / "short.gltf"), "short.gltf");
  std::string deep(10000, '[');
  write_text(dir / "deep.gltf", "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + deep + std::string(10000, ']') + "}");
  expect_error(rtm::load_source(dir / "deep.gltf"), "deep.gltf", "nested");
  write_text(dir / "garbage.gltf", "not json at all");
  expect_error(rtm::load_source(dir / "garbage.gltf"), "garbage.gltf");
  expect_error(rtm::load_source(dir / "missing.gltf"), "missing.gltf");
}

/// Writes the square asset, lets `edit` change its rtmesh extras, reloads.
rtm::Result<rtm::Asset> edited_square(const TempDir& dir, const std::string& name,
                                      const std::function<void(json&, json&)>& edit,
                                      const rtm::BakedMesh& baked = square_baked()) {
  const fs::path p = dir / name;
  EXPECT_TRUE(rtm::write_asset(square_scene(), std::vector<rtm::BakedMesh>{baked}, p).ok());
  json j = json::parse(read_bytes(p));
  edit(j, j["meshes"][0]["primitives"][0]["extras"]["rtmesh"]);
  write_text(p, j.dump());
  return rtm::load_asset(p);
}

TEST(AssetErrors, ExtrasVersionAndContent) {
  TempDir dir;
  auto ok = edited_square(dir, "plain.gltf", [](json&, json&) {});
  EXPECT_TRUE(ok.ok()) << err(ok);
  expect_error(edited_square(dir, "v2.gltf", [](json&, json& r) { r["version"] = 2; }), "v2.gltf",
               "meshes[0].primitives[0]: extras.rtmesh.version 2 unsupported (this reader knows 1)");
  expect_error(edited_square(dir, "v64.gltf", [](json&, json& r) { r["version"] = 4294967297ull; }), "v64.gltf",
               "unsupported");
  expect_error(edited_square(dir, "range.gltf", [](json&, json& r) { r["chart_uv"] = 999; }), "range.gltf",
               "extras.rtmesh.chart_uv: accessor 999 out of range");
  expect_error(edited_square(dir, "type.gltf", [](json&, json& r) { r["chart_uv"] = r["chart_vertices"]; }),
               "type.gltf", "extras.rtmesh.chart_uv: accessors[");
  expect_error(edited_square(dir, "count.gltf", [](json&, json& r) { r["chart_count"] = 2; }), "count.gltf",
               "chart_vertex_offsets");
  expect_error(edited_square(dir, "faces.gltf", [](json&, json& r) { r["face_chart"] = r["corners"]; }),
               "faces.gltf", "face_chart");
  expect_error(edited_square(dir, "nokey.gltf", [](json&, json& r) { r.erase("chart_vertex_offsets"); }),
               "nokey.gltf", "chart_vertex_offsets: missing");
  expect_error(edited_square(dir, "none.gltf", [](json& j, json&) { j["meshes"][0]["primitives"][0].erase("extras"); }),
               "none.gltf", "not a baked rtmesh asset");
  expect_error(edited_square(dir, "methods.gltf", [](json&, json& r) { r["methods"] = json::array({1}); }),
               "methods.gltf", "methods");
  expect_error(rtm::load_asset(data("torusknot.gltf")), "torusknot.gltf", "not a baked rtmesh asset");
}

TEST(AssetErrors, ExtrasValues) {
  TempDir dir;
  // A NaN weight, a boundary index past its chart, a vertex id past the mesh:
  // edit the binary data of the .gltf's rtmesh buffer.
  // The square with the greedy's keys and removal errors (one per vertex).
  rtm::BakedMesh with_errors = square_baked();
  const std::size_t nv = square_scene().primitives[0].mesh.positions.size();
  with_errors.lod_greedy.assign(nv, 0.5f);
  with_errors.lod_error.assign(nv, 0.25f);
  with_errors.lod_error[0] = std::numeric_limits<float>::max();  // never removed
  auto edit_data = [&](const std::string& name, const char* key, std::size_t element, const void* value) {
    return edited_square(dir, name, [&](json& j, json& r) {
      const json& acc = j["accessors"][r[key].get<int>()];
      const json& view = j["bufferViews"][acc["bufferView"].get<int>()];
      json& buf = j["buffers"][view["buffer"].get<int>()];
      const std::string uri = buf["uri"];
      const std::string b64 = uri.substr(uri.find(',') + 1);
      // decode, patch, encode
      std::vector<unsigned char> bytes;
      auto val = [](char c) -> int {
        const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        const char* p = std::strchr(t, c);
        return p && c ? int(p - t) : -1;
      };
      unsigned acc_bits = 0;
      int n = 0;
      for (char c : b64) {
        const int v = val(c);
        if (v < 0) continue;
        acc_bits = (acc_bits << 6) | unsigned(v);
        if ((n += 6) >= 8) {
          n -= 8;
          bytes.push_back((unsigned char)((acc_bits >> n) & 0xFF));
        }
      }
      const std::size_t at = view.value("byteOffset", 0u) + acc.value("byteOffset", 0u) + 4 * element;
      std::memcpy(&bytes[at], value, 4);
      buf["uri"] = "data:application/octet-stream;base64," + base64(bytes);
    }, with_errors);
  };
  {  // round trip
    auto a = edited_square(dir, "errors.gltf", [](json&, json&) {}, with_errors);
    ASSERT_TRUE(a.ok()) << err(a);
    EXPECT_EQ(a->primitives[0].baked.lod_error, with_errors.lod_error);
    EXPECT_EQ(a->primitives[0].baked.lod_greedy, with_errors.lod_greedy);
  }
  const float minus = -1.0f, inf = std::numeric_limits<float>::infinity(), two = 2.0f;
  expect_error(edit_data("eneg.gltf", "lod_error", 1, &minus), "eneg.gltf", "extras.rtmesh.lod_error: entry 1");
  expect_error(edit_data("einf.gltf", "lod_error", 2, &inf), "einf.gltf", "element 2 is not finite");
  expect_error(edit_data("gkey.gltf", "lod_greedy", 1, &two), "gkey.gltf", "lod_greedy: entry 1 = 2");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_error(edit_data("nan.gltf", "chart_weights", 2, &nan), "nan.gltf", "chart_weights");
  const std::uint32_t nine = 9;
  expect_error(edit_data("bnd.gltf", "boundary", 1, &nine), "bnd.gltf", "extras.rtmesh.boundary: entry 1 = 9");
  expect_error(edit_data("vid.gltf", "chart_vertices", 3, &nine), "vid.gltf", "chart_vertices: entry 3 = 9");
  expect_error(edit_data("fc.gltf", "face_chart", 1, &nine), "fc.gltf", "face_chart: entry 1 = 9");
  const std::uint32_t five = 5;
  expect_error(edit_data("off.gltf", "chart_vertex_offsets", 1, &five), "off.gltf", "chart_vertex_offsets");
}

TEST(AssetErrors, WriteRefusesBadInput) {
  TempDir dir;
  const rtm::SourceScene s = square_scene();
  const std::vector<rtm::BakedMesh> good = {square_baked()};
  ASSERT_TRUE(rtm::write_asset(s, good, dir / "a.gltf").ok());
  const auto before = read_bytes(dir / "a.gltf");

  // Never overwrite the input.
  auto loaded = rtm::load_source(dir / "a.gltf");
  ASSERT_TRUE(loaded.ok()) << err(loaded);
  expect_error(rtm::write_asset(*loaded, good, dir / "a.gltf"), "a.gltf", "input");
  expect_error(rtm::write_asset(*loaded, good, dir / "." / "a.gltf"), "a.gltf", "input");
  EXPECT_EQ(read_bytes(dir / "a.gltf"), before);

  auto bad = good;
  bad[0].charts[0].uv.pop_back();
  expect_error(rtm::write_asset(s, bad, dir / "b.gltf"), "b.gltf", "uv");
  bad = good;
  bad[0].face_chart = {0};
  expect_error(rtm::write_asset(s, bad, dir / "b.gltf"), "b.gltf", "face_chart");
  bad = good;
  bad[0].charts[0].vertices[1] = 4;
  expect_error(rtm::write_asset(s, bad, dir / "b.gltf"), "b.gltf", "out of range");
  bad = good;
  bad[0].charts[0].weights[0] = std::numeric_limits<float>::infinity();
  expect_error(rtm::write_asset(s, bad, dir / "b.gltf"), "b.gltf", "finite");
  expect_error(rtm::write_asset(s, {}, dir / "b.gltf"), "b.gltf");
  expect_error(rtm::write_asset(s, good, dir / "b.obj"), "b.obj", ".gltf or .glb");
  expect_error(rtm::write_asset(s, good, dir / "no" / "such" / "dir" / "b.gltf"), "b.gltf");
  EXPECT_FALSE(fs::exists(dir / "b.gltf"));
  EXPECT_TRUE(no_temporaries(dir.path()));
  EXPECT_FALSE(fs::exists(dir / "b.obj"));
}

}  // namespace
