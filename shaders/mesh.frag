#version 450
layout(location = 0) in vec3 v_normal;
layout(location = 1) flat in uint v_chart;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in vec4 v_color;
layout(location = 4) in vec3 v_model;
layout(set = 0, binding = 0) uniform sampler2D base_color;
layout(push_constant) uniform Push {
  mat4 mvp;
  vec4 normal0;  // w: morph t
  vec4 normal1;  // w: base-color factor (unorm4x8 bits)
  vec4 normal2;  // w: back-face colour (unorm4x8 bits); a > 0.5: back faces flat —
                 // seen through a crack in a closed, consistently oriented mesh
  vec4 light;    // xyz: light direction (world), w: flags: 1 chart colours, 2 wireframe, 4 material
} pc;
layout(location = 0) out vec4 out_color;

vec3 chart_color(uint c) {
  uint h = c * 2654435761u;
  return vec3(float((h >> 8) & 255u), float((h >> 16) & 255u), float((h >> 24) & 255u)) / 255.0 * 0.6 + 0.3;
}

void main() {
  uint flags = floatBitsToUint(pc.light.w);
  // The wireframe overlay pass (VK_POLYGON_MODE_LINE pipeline) draws dark lines.
  if ((flags & 2u) != 0u) {
    out_color = vec4(0.06, 0.06, 0.08, 1.0);
    return;
  }
  // A mirroring model matrix (16) reverses the winding: front is then the other side.
  bool front = gl_FrontFacing != ((flags & 16u) != 0u);
  vec4 back = unpackUnorm4x8(floatBitsToUint(pc.normal2.w));
  if (!front && back.a > 0.5) {
    out_color = vec4(back.rgb, 1.0);
    return;
  }
  vec3 n;
  if ((flags & 8u) != 0u) {
    // Flat: the face normal from the derivatives of the model-space position,
    // through the normal matrix. With the y-flipped viewport it points away from
    // the viewer; negated, it faces the viewer on both sides (16: a mirroring
    // model matrix turns it around once more).
    mat3 nm = mat3(pc.normal0.xyz, pc.normal1.xyz, pc.normal2.xyz);
    n = -normalize(nm * cross(dFdx(v_model), dFdy(v_model)));
    if ((flags & 16u) != 0u) n = -n;
  } else {
    n = normalize(v_normal);
    if (!front) n = -n;
  }
  float diffuse = max(dot(n, normalize(-pc.light.xyz)), 0.0);
  vec3 base;
  if ((flags & 1u) != 0u)
    base = chart_color(v_chart);
  else if ((flags & 4u) != 0u)
    base = (unpackUnorm4x8(floatBitsToUint(pc.normal1.w)) * texture(base_color, v_uv) * v_color).rgb;
  else
    base = vec3(0.75, 0.72, 0.68) * v_color.rgb;
  out_color = vec4(base * (0.25 + 0.75 * diffuse), 1.0);
}
