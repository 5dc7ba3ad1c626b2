// walkthrough/options.h — the command line (main.cpp's header comment has
// the modes). Errors are thrown as Failure naming the option.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "lod_scene.h"

namespace walkthrough {

struct Options {
  bool help = false;
  std::vector<std::filesystem::path> assets;
  std::filesystem::path scene_path, asset_dir, out_dir = "walkthrough_out";
  bool headless = false, force_window = false, no_png = false, wireframe = false, validation = false, json = false;
  int frames = 120;
  bool frames_given = false;
  std::uint32_t width = 640, height = 360;
  float lod_bias = 0.0f;
  std::optional<float> pixel_error;
  bool soak = false;
  int rss_every = 1000;
  std::optional<double> max_rss_growth;
  std::optional<LodMode> lod_mode;  ///< --lod-mode; empty: one RtMeshInstance per object
};

Options parse_options(int argc, char** argv);
const char* usage();

}  // namespace walkthrough
