// The walkthrough's command line (options.h).
#include "options.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace walkthrough {

namespace {

void parse_size(const std::string& s, uint32_t& w, uint32_t& h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || x != 'x' || a < 16 || b < 16 || a > 8192 ||
      b > 8192)
    fail("--size must be WxH with 16 <= W, H <= 8192 (got '" + s + "')");
  w = a, h = b;
}

const char* const kUsage =
    "usage: walkthrough [ASSET ...] [--scene SCENE.json] [--asset-dir DIR] [--headless | --window]\n"
    "                   [--frames N] [--size WxH] [-o OUT_DIR] [--no-png] [--pixel-error P] [--lod-bias B]\n"
    "                   [--wireframe] [--lod-mode full|rt|chain] [--validation] [--json]\n"
    "A scene of baked assets (rtmesh bake / morph-bake) along a scripted camera path. Screen-space LOD\n"
    "(a vertex stays while its removal error projects above the pixel tolerance), morph assets\n"
    "ping-pong in t. Headless (no display or --headless): N frames offscreen (lavapipe), PNGs in\n"
    "OUT_DIR, a timing summary. With a display: fly the camera (WASD/QE, Shift, arrows or left-drag),\n"
    "[ ] tolerance / LOD bias, , . morph t, Space animate, M LOD mode (--lod-mode), Esc quit.\n"
    "  ASSET ...        assets placed in a row (radius 1, 3 apart); or --scene (see samples/walkthrough/scene.json)\n"
    "  --asset-dir DIR  folder the scene's relative asset paths are in (default: the scene's folder)\n"
    "  --frames N       headless frames (default 120); in a window: quit after N frames\n"
    "  --size WxH       image / initial window size (default 640x360)\n"
    "  -o OUT_DIR       PNG folder (default walkthrough_out)\n"
    "  --pixel-error P  screen-space tolerance in pixels (default 1, or the scene's camera.pixel_error)\n"
    "  --lod-bias B     log2 bias on every distance level (lod \"distance\" objects; +1 = twice the vertices)\n"
    "  --lod-mode M     LOD objects drawn from shared assets: full (detail), rt (RtLodCache), chain (meshopt\n"
    "                   LOD chain); M in a window switches. Default: one RtMeshInstance per object\n"
    "  --validation     VK_LAYER_KHRONOS_validation; any message fails the run\n"
    "  --soak           a new selection for every object every frame (LOD level, morph t); resident memory\n"
    "                   sampled every --rss-every N frames (default 1000), its growth after the first\n"
    "                   10 % of the frames reported; --max-rss-growth P fails the run above P percent\n"
    "  --json           print the summary as one JSON object\n";

}  // namespace

const char* usage() { return kUsage; }

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + ": needs a value");
      return argv[++i];
    };
    auto number = [&](const std::string& v) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !std::isfinite(x)) fail(a + ": not a number: '" + v + "'");
      return x;
    };
    if (a == "--help" || a == "-h") {
      o.help = true;
      return o;
    } else if (a == "--scene") o.scene_path = next();
    else if (a == "--asset-dir") o.asset_dir = next();
    else if (a == "--headless") o.headless = true;
    else if (a == "--window") o.force_window = true;
    else if (a == "--frames") {
      const double f = number(next());
      if (f < 1 || f > 100000 || f != std::floor(f)) fail("--frames must be an integer in [1, 100000]");
      o.frames = int(f);
      o.frames_given = true;
    } else if (a == "--size") parse_size(next(), o.width, o.height);
    else if (a == "-o") o.out_dir = next();
    else if (a == "--no-png") o.no_png = true;
    else if (a == "--lod-bias") {
      o.lod_bias = float(number(next()));
      if (std::abs(o.lod_bias) > 8) fail("--lod-bias must be in [-8, 8]");
    } else if (a == "--pixel-error") {
      o.pixel_error = float(number(next()));
      if (!(*o.pixel_error > 0 && *o.pixel_error <= 1000)) fail("--pixel-error must be in (0, 1000]");
    } else if (a == "--soak") o.soak = true;
    else if (a == "--rss-every") {
      const double v = number(next());
      if (v < 1 || v > 100000 || v != std::floor(v)) fail("--rss-every must be an integer in [1, 100000]");
      o.rss_every = int(v);
    } else if (a == "--max-rss-growth") {
      o.max_rss_growth = number(next());
      if (!(*o.max_rss_growth >= 0)) fail("--max-rss-growth must be >= 0 (percent)");
    } else if (a == "--lod-mode") {
      o.lod_mode = parse_lod_mode(next(), a);
      if (*o.lod_mode == LodMode::chain && !chain_available()) fail("--lod-mode chain: built without meshoptimizer");
    } else if (a == "--wireframe") o.wireframe = true;
    else if (a == "--validation") o.validation = true;
    else if (a == "--json") o.json = true;
    else if (!a.empty() && a[0] == '-') fail("unknown option " + a + " (see --help)");
    else o.assets.emplace_back(a);
  }
  if (o.headless && o.force_window) fail("--headless and --window exclude each other");
  if (o.lod_mode && o.soak) fail("--soak posts selections to instances: not with --lod-mode");
  if (o.scene_path.empty() == o.assets.empty())
    fail(o.assets.empty() ? "no scene: give ASSET paths or --scene SCENE.json (see --help)"
                          : "give either ASSET paths or --scene, not both");

  return o;
}

}  // namespace walkthrough
