// rt_mesh/triangulation_json.h — the `rtmesh regularize` input format.
//
// {"points": [[x, y], ...], "triangles": [[i, j, k], ...]}; other keys are ignored.
#pragma once

#include <string_view>

#include "rt_mesh/result.h"
#include "rt_mesh/triangulation.h"

namespace rtm {

/// Parses the JSON text. `name` (usually the file name) starts every error:
/// "in.json: points[3]: expected [x, y] with two finite numbers". Only the
/// format is checked here; analyze_triangulation() checks the geometry.
Result<Triangulation2> parse_triangulation_json(std::string_view text, std::string_view name);

}  // namespace rtm
