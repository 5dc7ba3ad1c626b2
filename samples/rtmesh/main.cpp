// rtmesh — command-line front end of the rt_mesh library (docs/DESIGN.md "Command line").
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

const Command kCommands[] = {
    {"bake", "mesh (.obj/.gltf/.glb) -> verified glTF asset with per-chart uv and weights", cmd_bake},
    {"verify", "rebuild every chart of an asset from its stored values and compare", cmd_verify},
    {"info", "summary of a baked asset", cmd_info},
    {"lod", "one level of detail of an asset (curvature/roi/subdiv keys) -> OBJ", cmd_lod},
    {"morph-bake", "two meshes of different connectivity -> morph asset (t=0 source, t=1 destination, verified)",
     cmd_morph_bake},
    {"morph", "the mesh of a morph asset at t -> OBJ", cmd_morph},
    {"render", "one offscreen frame of an asset at a LOD level and morph t -> PNG (Vulkan)", cmd_render},
    {"bench", "rebuild timings of a baked asset vs a CGAL baseline in the same run", cmd_bench},
    {"regularize", "weights that make a 2D triangulation regular (LP or lifting), verified", cmd_regularize},
};

void usage(std::FILE* to) {
  std::fprintf(to, "usage: rtmesh <command> [options]   (rtmesh <command> --help for details)\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(to, "  %-12s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  // Resource limit for untrusted assets (rt_mesh/asset.h LoadLimits): a bad
  // value is an error, not silently the default.
  if (const char* env = std::getenv("RTMESH_MAX_BUFFER_BYTES"); env && *env) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(env, &end, 10);
    if (errno != 0 || *end != '\0' || v == 0 || env[0] == '-') {
      std::fprintf(stderr, "rtmesh: RTMESH_MAX_BUFFER_BYTES='%s' is not a positive integer (bytes)\n", env);
      return 2;
    }
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(stdout);
    return 0;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  bool json = false;
  for (const std::string& a : args) json |= a == "--json";
  for (const Command& c : kCommands)
    if (name == c.name) return cli::run_tool("rtmesh", c.name, json, [&] { return c.run(args); });
  std::fprintf(stderr, "rtmesh: unknown command '%s'\n", name.c_str());
  usage(stderr);
  return 2;
}
