// rt_mesh/asset/json.h — the JSON inputs: the `rtmesh regularize` format and
// the morph bake's control pairs.
#pragma once

#include <filesystem>
#include <string_view>
#include <vector>

#include "rt_mesh/core/math.h"
#include "rt_mesh/core/result.h"
#include "rt_mesh/core/triangulation.h"

namespace rtm {

/// Parses {"points": [[x, y], ...], "triangles": [[i, j, k], ...]} (other
/// keys are ignored). `name` (usually the file name) starts every error:
/// "in.json: points[3]: expected [x, y] with two finite numbers". Only the
/// format is checked here; analyze_triangulation() checks the geometry.
/// O(text size), like the two readers below.
Result<Triangulation2> parse_triangulation_json(std::string_view text, std::string_view name);

/// A control point on each mesh of a morph, in that mesh's own coordinates.
struct MorphPair {
  Vec3 source, destination;
};

/// Parses `{"pairs": [{"source": [x,y,z], "destination": [x,y,z]}, ...]}`
/// (at least 2 pairs). `name` starts every error, which names the pair.
Result<std::vector<MorphPair>> parse_pairs_json(std::string_view text, std::string_view name);
/// Reads a pairs file (parse_pairs_json on its text; errors name the file).
Result<std::vector<MorphPair>> load_pairs(const std::filesystem::path& path);

}  // namespace rtm
