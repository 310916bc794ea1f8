// SPDX-License-Identifier: Apache-2.0
// The material view: the PTM's PBR maps (ptm::computeSurfaceMaps, material.png: base colour RGB and
// roughness A; the normals are the viewer's normals.png) shaded on the same object by a
// metallic-roughness model (Lambert diffuse + GGX specular, F0 = 0.04, metallic 0), beside the PTM
// itself: `compare=material` shows it right of the split. It shows what a glTF export of
// `ptmkit material` keeps of the PTM (docs/materials.md) and what it loses. Occlusion and height are
// left out here: they need the relief's integration, which the viewer does not run.
(function (root) {
  "use strict";

  const fragment = `#version 300 es
precision highp float;
uniform sampler2D u_normals;   // float RGB, the CPU's normals (tangent space: x image right, y image up)
uniform sampler2D u_material;  // RGBA8: base colour (the file's encoding), roughness
uniform vec3 u_light;          // unit light, world space
uniform vec3 u_camera;
in vec3 v_position;
in vec3 v_normal;
in vec3 v_tangent;
in vec3 v_bitangent;
in vec2 v_texcoord;
out vec4 outColor;
void main() {
  const float PI = 3.14159265358979;
  vec3 n = normalize(v_normal);
  vec3 t = normalize(v_tangent - n * dot(n, v_tangent));
  vec3 b = normalize(v_bitangent - n * dot(n, v_bitangent) - t * dot(t, v_bitangent));
  vec3 local = texture(u_normals, v_texcoord).rgb;
  local = dot(local, local) > 0.0 ? normalize(local) : vec3(0.0, 0.0, 1.0);
  vec3 N = normalize(mat3(t, b, n) * local);
  vec4 m = texture(u_material, v_texcoord);
  float rough = max(m.a, 0.05), alpha = rough * rough, a2 = alpha * alpha;
  vec3 L = normalize(u_light), V = normalize(u_camera - v_position), H = normalize(L + V);
  float NL = max(dot(N, L), 0.0), NV = max(dot(N, V), 1e-4), NH = max(dot(N, H), 0.0), VH = max(dot(V, H), 0.0);
  float d = NH * NH * (a2 - 1.0) + 1.0;
  float D = a2 / (PI * d * d);
  float k = (rough + 1.0) * (rough + 1.0) / 8.0;
  float G = NL / (NL * (1.0 - k) + k) * NV / (NV * (1.0 - k) + k);
  float F = 0.04 + 0.96 * pow(1.0 - VH, 5.0);
  float spec = D * G * F / max(4.0 * NL * NV, 1e-4);
  // Display-referred like the PTM's own rendering (a matte PTM pixel shows albedo * n.l).
  vec3 rgb = (m.rgb * (1.0 - F) + vec3(spec * PI)) * NL;
  outColor = vec4(clamp(rgb, 0.0, 1.0), 1.0);
}`;

  /** The material texture (decoded material.png: 8-bit RGBA) as a mipmapped RGBA8 texture. */
  function upload(gl, png) {
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, png.width, png.height, 0, gl.RGBA, gl.UNSIGNED_BYTE, png.data);
    gl.generateMipmap(gl.TEXTURE_2D);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
    return tex;
  }

  const api = { fragment, upload };
  if (typeof module !== "undefined" && module.exports) module.exports = api;
  else root.PtmMaterial = api;
})(typeof self !== "undefined" ? self : this);
