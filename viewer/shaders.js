// SPDX-License-Identifier: Apache-2.0
// GLSL ES 3.00 sources of the viewer (WebGL2). One fragment source, specialised by #defines:
//   RGB_PTM  the PTM has one polynomial per colour (6 texture layers) instead of LRGB (3 layers)
//   HSH      an HSH .rti: BANDS (1 or 3) x TERMS (1, 4 or 9) coefficients in LAYERS layers
//   FLAT     view=flat: texelFetch of level 0, one fragment per PTM pixel, light given directly
// The relighting mirrors the core operation by operation, in float math — ptm::relight
// (core/src/relight/relight.cpp) for PTMs, ptm::hshBasis and relightRtiFloat
// (core/src/rti/rti.cpp, core/src/rti/rti_relight.cpp) for HSH — so the flat view
// reproduces the CPU's 8-bit output (see README: precision).
(function (root) {
  "use strict";

  const vertex3d = `#version 300 es
in vec3 a_position;
in vec3 a_normal;
in vec3 a_tangent;    // direction of the image's x axis (texture s) on the surface
in vec3 a_bitangent;  // direction of the image's up axis (texture -t) on the surface
in vec2 a_texcoord;
uniform mat4 u_model;       // rotation only
uniform mat4 u_viewProj;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_tangent;
out vec3 v_bitangent;
out vec2 v_texcoord;
void main() {
  vec4 p = u_model * vec4(a_position, 1.0);
  v_position = p.xyz;
  v_normal = mat3(u_model) * a_normal;
  v_tangent = mat3(u_model) * a_tangent;
  v_bitangent = mat3(u_model) * a_bitangent;
  v_texcoord = a_texcoord;
  gl_Position = u_viewProj * p;
}`;

  // A triangle covering the viewport (flat view).
  const vertexFlat = `#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

  const fragment = `
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler2DArray;

#if defined(HSH)
// LAYERS, BANDS and TERMS are defined by fragmentSource
#elif defined(RGB_PTM)
#define LAYERS 6
#else
#define LAYERS 3
#endif

uniform sampler2DArray u_coeffs;   // RGB8 layers: LRGB a0a1a2, a3a4a5, RGB; RGB PTM: R(a0a1a2, a3a4a5), G.., B..;
                                   // HSH: the planes (band b, term t) at b * TERMS + t, three per layer
uniform sampler2D u_normals;       // float RGB, the CPU's per-pixel normals (ptm::computeNormals)
uniform vec3 u_mul[LAYERS];        // coefficient = sample * mul + add, per layer and channel
uniform vec3 u_add[LAYERS];
uniform int u_mode;                // 0 default, 1 diffuse gain, 2 specular, 3 normals
uniform float u_gain, u_kd, u_ks, u_exponent;
uniform vec3 u_light;              // unit light; FLAT: in image axes, else in world space
uniform vec3 u_bakeLight;          // the conventional texture's fixed light (image axes)
uniform float u_split;             // fragments with x < u_split (pixels) show the PTM, the rest the conventional texture
uniform vec3 u_camera;

#ifndef FLAT
in vec3 v_position;
in vec3 v_normal;
in vec3 v_tangent;
in vec3 v_bitangent;
in vec2 v_texcoord;
#endif
out vec4 outColor;

struct Pixel {
  float c[3 * LAYERS];  // coefficients in core's plane order (float units)
  vec3 n;               // normal
};

#ifdef HSH
// ptm::hshBasis: H0..H8 of the light (normalised; below the horizon on it, cos(theta) clamped to
// [0, 1]). cos(phi), sin(phi) as x/r, y/r: where r = 0, s = 0 and c*c - c = 0 silence them.
void hshBasis(vec3 light, out float h[9]) {
  const float PI = 3.14159265358979;
  vec3 l = normalize(light);
  float r = length(l.xy);
  float cp = r > 0.0 ? l.x / r : 1.0, sp = r > 0.0 ? l.y / r : 0.0;
  float c = clamp(l.z, 0.0, 1.0);
  float s = sqrt(max(0.0, c - c * c));  // as Universal RTI viewers evaluate it
  float c2p = cp * cp - sp * sp, s2p = 2.0 * sp * cp;
  h[0] = 1.0 / sqrt(2.0 * PI);
  h[1] = sqrt(6.0 / PI) * cp * s;
  h[2] = sqrt(3.0 / (2.0 * PI)) * (2.0 * c - 1.0);
  h[3] = sqrt(6.0 / PI) * sp * s;
  h[4] = sqrt(30.0 / PI) * c2p * (c * c - c);
  h[5] = sqrt(30.0 / PI) * cp * (2.0 * c - 1.0) * s;
  h[6] = sqrt(5.0 / (2.0 * PI)) * (1.0 - 6.0 * c + 6.0 * c * c);
  h[7] = sqrt(30.0 / PI) * sp * (2.0 * c - 1.0) * s;
  h[8] = sqrt(30.0 / PI) * s2p * (c * c - c);
}

// The unclamped value of band b under the basis h.
float bandValue(Pixel p, int b, float h[9]) {
  float sum = 0.0;
  for (int t = 0; t < TERMS; ++t) sum += p.c[b * TERMS + t] * h[t];
  return sum;
}

// The light above (lu, lv), kept a little inside the unit disc (rti_relight.cpp: lightAbove).
vec3 lightAbove(float lu, float lv) {
  float r = sqrt(lu * lu + lv * lv), rMax = 1.0 - 2e-3;
  if (r > rMax) { lu *= rMax / r; lv *= rMax / r; }
  return vec3(lu, lv, sqrt(max(0.0, 1.0 - lu * lu - lv * lv)));
}

// Diffuse gain of band b: g*f(l) + (1-g)*T(l), T the tangent plane of f over (lu, lv) at the
// normal, its gradient by central differences of the basis (rti_relight.cpp: tangentAt).
float gainBand(Pixel p, int b, float value, vec3 l) {
  const float d = 1e-3;
  vec3 n = lightAbove(p.n.x, p.n.y);
  float h0[9], hu1[9], hu0[9], hv1[9], hv0[9];
  hshBasis(n, h0);
  hshBasis(lightAbove(n.x + d, n.y), hu1);
  hshBasis(lightAbove(n.x - d, n.y), hu0);
  hshBasis(lightAbove(n.x, n.y + d), hv1);
  hshBasis(lightAbove(n.x, n.y - d), hv0);
  float v = 0.0, du = 0.0, dv = 0.0;
  for (int t = 0; t < TERMS; ++t) {
    float c = p.c[b * TERMS + t];
    v += c * h0[t];
    du += c * (hu1[t] - hu0[t]);
    dv += c * (hv1[t] - hv0[t]);
  }
  float plane = v + du / (2.0 * d) * (l.x - p.n.x) + dv / (2.0 * d) * (l.y - p.n.y);
  return u_gain * value + (1.0 - u_gain) * plane;
}

// The unclamped colour of one pixel (as for PTMs below), a 1-band image repeating its band.
vec3 shade(Pixel p, vec3 light, vec3 v, int mode) {
  if (mode == 3) return (p.n + 1.0) * 0.5;
  vec3 l = normalize(light);
  float h[9];
  hshBasis(l, h);
  vec3 band;
  for (int k = 0; k < 3; ++k) band[k] = bandValue(p, min(k, BANDS - 1), h);
  if (mode == 1) {
    vec3 rgb;
    for (int k = 0; k < 3; ++k) rgb[k] = gainBand(p, min(k, BANDS - 1), band[k], l);
    return rgb;
  }
  if (mode != 2) return band;
  // Specular, as for RGB PTMs: kd*f_c + ks*max(0, n.H)^e * Y.
  vec3 hv = l + v;
  float spec = 0.0;
  if (dot(hv, hv) > 0.0) spec = u_ks * pow(max(0.0, dot(p.n, normalize(hv))), u_exponent);
  float Y = 0.299 * band.r + 0.587 * band.g + 0.114 * band.b;
  return u_kd * band + spec * Y;
}
#else
// ptm::lightToUV: (x, y) of the unit light; below the horizon the paper's extrapolation.
vec2 lightToUV(vec3 l) {
  if (l.z >= 0.0) return l.xy;
  float r = length(l.xy);
  float s = 1.0 - l.z;
  if (r == 0.0) return vec2(s, 0.0);
  return l.xy / r * s;
}

float poly(float a0, float a1, float a2, float a3, float a4, float a5, vec2 uv) {
  return a0 * (uv.x * uv.x) + a1 * (uv.y * uv.y) + a2 * (uv.x * uv.y) + a3 * uv.x + a4 * uv.y + a5;
}
float polyAt(Pixel p, int first, vec2 uv) {
  return poly(p.c[first], p.c[first + 1], p.c[first + 2], p.c[first + 3], p.c[first + 4], p.c[first + 5], uv);
}

// Malzbender's diffuse gain applied to the polynomial starting at c[first], then evaluated.
float gainPoly(Pixel p, int first, vec2 uv) {
  float a0 = p.c[first], a1 = p.c[first + 1], a2 = p.c[first + 2];
  float a3 = p.c[first + 3], a4 = p.c[first + 4], a5 = p.c[first + 5];
  float nu = p.n.x, nv = p.n.y, g = u_gain, k = 1.0 - g;
  float b3 = k * (2.0 * a0 * nu + a2 * nv) + a3;
  float b4 = k * (2.0 * a1 * nv + a2 * nu) + a4;
  float b5 = k * (a0 * nu * nu + a1 * nv * nv + a2 * nu * nv) + (a3 - b3) * nu + (a4 - b4) * nv + a5;
  return poly(g * a0, g * a1, g * a2, b3, b4, b5, uv);
}

// The unclamped colour of one pixel for the light l and the view direction v (both unit, in
// the pixel's frame: x image right, y image up, z out of the surface), in u_mode.
vec3 shade(Pixel p, vec3 l, vec3 v, int mode) {
  vec2 uv = lightToUV(l);
  if (mode == 3) return (p.n + 1.0) * 0.5;
#ifdef RGB_PTM
  if (mode == 1) return vec3(gainPoly(p, 0, uv), gainPoly(p, 6, uv), gainPoly(p, 12, uv));
  vec3 rgb = vec3(polyAt(p, 0, uv), polyAt(p, 6, uv), polyAt(p, 12, uv));
#else
  if (mode == 1) return vec3(p.c[6], p.c[7], p.c[8]) * gainPoly(p, 0, uv);
  float L = polyAt(p, 0, uv);
  vec3 rgb = vec3(p.c[6], p.c[7], p.c[8]) * L;
#endif
  if (mode != 2) return rgb;
  // Specular: Blinn-Phong from the normal; no highlight when l = -v (no half vector).
  vec3 h = l + v;
  float spec = 0.0;
  if (dot(h, h) > 0.0) spec = u_ks * pow(max(0.0, dot(p.n, normalize(h))), u_exponent);
#ifdef RGB_PTM
  // the channel's own relit value plays colour * L, the luminance polynomial L
  float Y = 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;
  return u_kd * rgb + spec * Y;
#else
  return (u_kd * vec3(p.c[6], p.c[7], p.c[8]) + spec) * L;
#endif
}

#endif

void unpack(inout Pixel p, int layer, vec3 texel) {
  vec3 v = texel * u_mul[layer] + u_add[layer];
  p.c[3 * layer] = v.x;
  p.c[3 * layer + 1] = v.y;
  p.c[3 * layer + 2] = v.z;
}

#ifdef FLAT
Pixel fetchPixel(ivec2 xy) {
  Pixel p;
  for (int i = 0; i < LAYERS; ++i) unpack(p, i, texelFetch(u_coeffs, ivec3(xy, i), 0).rgb);
  p.n = texelFetch(u_normals, xy, 0).rgb;
  return p;
}

void main() {
  ivec2 size = textureSize(u_normals, 0);
  ivec2 xy = ivec2(int(gl_FragCoord.x), size.y - 1 - int(gl_FragCoord.y));  // image rows top first
  vec3 rgb = shade(fetchPixel(xy), u_light, vec3(0.0, 0.0, 1.0), u_mode);
  outColor = vec4(clamp(rgb, 0.0, 1.0), 1.0);
}
#else
Pixel samplePixel(vec2 st) {
  Pixel p;
  for (int i = 0; i < LAYERS; ++i) unpack(p, i, texture(u_coeffs, vec3(st, float(i))).rgb);
  vec3 n = texture(u_normals, st).rgb;  // filtered normals are shorter than 1: renormalise
  p.n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
  return p;
}

void main() {
  // The PTM's local frame at this fragment: lighting is evaluated with the light expressed in
  // it, so opposite sides of a curved object see opposite light directions.
  vec3 n = normalize(v_normal);
  vec3 t = normalize(v_tangent - n * dot(n, v_tangent));
  vec3 b = normalize(v_bitangent - n * dot(n, v_bitangent) - t * dot(t, v_bitangent));
  mat3 toLocal = transpose(mat3(t, b, n));
  vec3 view = normalize(u_camera - v_position);
  Pixel p = samplePixel(v_texcoord);
  vec3 rgb;
  if (gl_FragCoord.x < u_split) {
    rgb = shade(p, normalize(toLocal * u_light), normalize(toLocal * view), u_mode);
  } else {
    // Conventional texture: the PTM baked once under u_bakeLight (as a photo would be),
    // then shaded by the geometry only (Lambert), so its relief never responds to the light.
    rgb = clamp(shade(p, u_bakeLight, vec3(0.0, 0.0, 1.0), u_mode), 0.0, 1.0) * max(dot(n, u_light), 0.0);
  }
  outColor = vec4(clamp(rgb, 0.0, 1.0), 1.0);
}
#endif
`;

  /** Fragment source for the metadata of ptm.js (kind "lrgb" | "rgb" | "hsh"; an HSH image's
   *  bands, terms and layers) and the view (flat or not). */
  function fragmentSource(meta, flat) {
    let defines = flat ? "#define FLAT\n" : "";
    if (meta.kind === "rgb") defines += "#define RGB_PTM\n";
    if (meta.kind === "hsh")
      defines += "#define HSH\n#define BANDS " + meta.bands + "\n#define TERMS " + meta.terms + "\n#define LAYERS " +
                 meta.layers.length + "\n";
    return "#version 300 es\n" + defines + fragment;
  }

  const api = { vertex3d, vertexFlat, fragmentSource };
  if (typeof module !== "undefined" && module.exports) module.exports = api;
  else root.PtmShaders = api;
})(typeof self !== "undefined" ? self : this);
