// walkthrough/placement.h — an asset's primitives as its default scene's
// nodes place them, and as the scene places the object in the world.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "rt_mesh/asset/gltf.h"
#include "scene.h"

namespace walkthrough {

/// A primitive as the asset's default scene places it: its index and the
/// node's world matrix (a primitive no node places: once, untransformed).
struct NodePlacement {
  std::size_t primitive;
  glm::dmat4 world;
};

std::vector<NodePlacement> node_placements(const rtm::Asset& a);

/// Bounding sphere (box center) of every position an asset can show, as its
/// nodes place them (both morph ends included).
void asset_bounds(const rtm::Asset& a, glm::dvec3& center, double& radius);

/// Places a primitive in the world: through its node's matrix, recentred,
/// scaled to the object's radius, turned about +y by yaw, moved to its
/// position (positions, normals, removal errors and morph ends).
rtm::AssetPrimitive placed(rtm::AssetPrimitive p, glm::dvec3 center, double scale, const ObjectSpec& s,
                           const glm::dmat4& node = glm::dmat4(1.0));

}  // namespace walkthrough
