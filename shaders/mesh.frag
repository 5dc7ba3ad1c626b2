#version 450
layout(location = 0) in vec3 v_normal;
layout(location = 1) flat in uint v_chart;
layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 light_dir_t;
  vec4 params;        // x: 1 = chart colors, y: 1 = wireframe overlay
  vec4 back_color;    // a > 0.5: back faces in flat rgb — seen through a crack
                      // in a closed, consistently oriented mesh (crack test)
} pc;
layout(location = 0) out vec4 out_color;

vec3 chart_color(uint c) {
  uint h = c * 2654435761u;
  return vec3(float((h >> 8) & 255u), float((h >> 16) & 255u), float((h >> 24) & 255u)) / 255.0 * 0.6 + 0.3;
}

void main() {
  // params.y: wireframe overlay pass (VK_POLYGON_MODE_LINE pipeline) draws dark lines.
  if (pc.params.y > 0.5) {
    out_color = vec4(0.06, 0.06, 0.08, 1.0);
    return;
  }
  if (!gl_FrontFacing && pc.back_color.a > 0.5) {
    out_color = vec4(pc.back_color.rgb, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float diffuse = max(dot(n, normalize(-pc.light_dir_t.xyz)), 0.0);
  vec3 base = pc.params.x > 0.5 ? chart_color(v_chart) : vec3(0.75, 0.72, 0.68);
  out_color = vec4(base * (0.25 + 0.75 * diffuse), 1.0);
}
