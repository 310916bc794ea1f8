// SPDX-License-Identifier: Apache-2.0
// The web RTI format (info.json + JPEG coefficient planes, as relight writes and OpenLIME shows
// them), without DOM or WebGL: the info.json checks, the light weights of every type (ptm, hsh,
// sh, rbf, bilinear), the fragment shader of every colorspace (rgb, lrgb, mrgb, mycc) and mode,
// and the tile pyramid of the tiled layouts. Used by viewer2d.js in the page and by the browser
// tests under node. The formulas are OpenLIME's (src/ShaderRTI.js, src/LayoutTiles.js), so the
// page shows what OpenLIME shows for the same folder and light.
(function (root) {
  "use strict";

  const TYPES = ["ptm", "hsh", "sh", "rbf", "bilinear"];
  const COLORSPACES = ["rgb", "lrgb", "mrgb", "mycc"];
  const LAYOUTS = ["image", "deepzoom", "tarzoom", "itarzoom"];
  // The page's modes; "default" is OpenLIME's "light".
  const MODES = ["default", "normals", "diffuse", "gray-diffuse", "specular"];
  const MAX_SIDE = 1 << 20;  // a width or height beyond this is refused, not allocated
  const MAX_PLANES = 45;     // 15 JPEGs: the fragment shader's texture units (16) minus the normals
  // OpenLIME's HSH and SH weights use this rounded value of pi; the weights (hence the image) must
  // be the ones it computes.
  const OPENLIME_PI = 3.1415;
  const HSH_MIN_ELEVATION = 0.15;  // OpenLIME clamps theta to pi/2 - 0.15
  // The three lights OpenLIME relights with to estimate normals when the folder has none.
  const NORMAL_LIGHTS = [[0.612, 0.354, 0.707], [-0.612, 0.354, 0.707], [0, -0.707, 0.707]];

  function fail(field, why) {
    throw new Error("info.json: " + field + ": " + why);
  }
  function finiteArray(value, field, length) {
    if (!Array.isArray(value)) fail(field, "missing or not an array");
    if (length !== undefined && value.length !== length)
      fail(field, "has " + value.length + " values, expected " + length);
    for (const v of value) if (typeof v !== "number" || !Number.isFinite(v)) fail(field, "holds a non-number");
    return value;
  }
  function positiveInt(value, field, max) {
    if (!Number.isInteger(value) || value < 1 || value > max) fail(field, "must be an integer in 1.." + max);
    return value;
  }

  // Checks info.json and returns what the viewer uses. Throws an Error naming the field.
  function parseInfo(json) {
    if (!json || typeof json !== "object") fail("(file)", "not a JSON object");
    const info = {};
    info.width = positiveInt(json.width, "width", MAX_SIDE);
    info.height = positiveInt(json.height, "height", MAX_SIDE);
    if (json.format !== undefined && json.format !== "jpg") fail("format", "only \"jpg\" is supported");
    if (!TYPES.includes(json.type)) fail("type", "\"" + json.type + "\" is not one of " + TYPES.join(", "));
    if (!COLORSPACES.includes(json.colorspace))
      fail("colorspace", "\"" + json.colorspace + "\" is not one of " + COLORSPACES.join(", "));
    info.type = json.type, info.colorspace = json.colorspace;
    if (info.colorspace === "mycc") {
      info.yccplanes = finiteArray(json.yccplanes, "yccplanes", 3);
      for (const n of info.yccplanes) positiveIntOrZero(n, "yccplanes");
      info.nplanes = info.yccplanes[0] + info.yccplanes[1] + info.yccplanes[2];
    } else {
      info.yccplanes = [0, 0, 0];
      info.nplanes = json.nplanes;
    }
    positiveInt(info.nplanes, "nplanes", MAX_PLANES);
    info.njpegs = Math.ceil(info.nplanes / 3);  // three planes per JPEG, the last one's unused channels zero
    const material = Array.isArray(json.materials) ? json.materials[0] : undefined;
    if (!material || typeof material !== "object") fail("materials[0]", "missing");
    // Padded to whole JPEGs: a channel without a plane dequantises to 0.
    const padded = (a) => a.concat(Array(3 * info.njpegs - a.length).fill(0));
    info.scale = padded(finiteArray(material.scale, "materials[0].scale", info.nplanes));
    info.bias = padded(finiteArray(material.bias, "materials[0].bias", info.nplanes));
    info.normals = !!json.normals;
    info.pixelSizeInMM = typeof json.pixelSizeInMM === "number" ? json.pixelSizeInMM : 0;

    const planesPerColour = info.colorspace === "lrgb" ? info.nplanes - 3 : info.nplanes / 3;  // rgb: whole terms
    if (info.type === "ptm" || info.type === "hsh" || info.type === "sh") {
      if (!["rgb", "lrgb"].includes(info.colorspace))
        fail("colorspace", info.type + " folders are rgb or lrgb, not " + info.colorspace);
      const terms = info.type === "ptm" ? 6 : 9;
      const allowed = info.type === "ptm" ? [6] : info.type === "hsh" ? [1, 4, 9] : [1, 4, 9];
      if (!allowed.includes(planesPerColour))
        fail("nplanes", info.nplanes + " planes do not make a " + info.type + " " + info.colorspace + " image");
      info.terms = Math.min(terms, planesPerColour);
    } else {
      if (!["mrgb", "mycc"].includes(info.colorspace))
        fail("colorspace", info.type + " folders are mrgb or mycc, not " + info.colorspace);
      info.range = finiteArray(material.range, "materials[0].range", info.nplanes);
      if (info.type === "rbf") {
        info.lights = finiteArray(json.lights, "lights");
        if (info.lights.length < 3 || info.lights.length % 3) fail("lights", "not a list of x, y, z triples");
        info.ndimensions = info.lights.length / 3;
      } else {
        info.resolution = positiveInt(json.resolution, "resolution", 64);
        if (info.resolution < 2) fail("resolution", "must be at least 2");
        info.ndimensions = info.resolution * info.resolution;
      }
      const bytes = finiteArray(json.basis, "basis", (info.nplanes + 1) * info.ndimensions * 3);
      info.basis = decodeBasis(bytes, info);
    }
    return info;
  }
  function positiveIntOrZero(n, field) {
    if (!Number.isInteger(n) || n < 0 || n > MAX_PLANES) fail(field, "must hold integers in 0.." + MAX_PLANES);
  }

  // The PCA basis as floats: the mean (plane 0) as byte / 255, the components (byte - 127) / range.
  function decodeBasis(bytes, info) {
    const out = new Float32Array(bytes.length);
    const perPlane = info.ndimensions * 3;
    for (let i = 0; i < bytes.length; ++i) {
      const plane = Math.floor(i / perPlane);
      out[i] = plane === 0 ? bytes[i] / 255 : (bytes[i] - 127) / info.range[plane - 1];
    }
    return out;
  }

  // The light on the unit hemisphere as OpenLIME makes it: (x, y) pulled into the unit disc, z >= 0.
  function hemisphereLight(x, y) {
    const r = Math.hypot(x, y);
    if (r > 1) x /= r, y /= r;
    return [x, y, Math.sqrt(Math.max(0, 1 - x * x - y * y))];
  }

  function termWeights(type, v) {
    if (type === "ptm") return [1, v[0], v[1], v[0] * v[0], v[0] * v[1], v[1] * v[1]];
    const PI = OPENLIME_PI;
    if (type === "sh") {
      const A = 0.5 * Math.sqrt(3 / PI), B = 0.5 * Math.sqrt(15 / PI);
      return [0.5 / Math.sqrt(PI), A * v[0], A * v[2], A * v[1], B * v[0] * v[1], B * v[0] * v[2],
              0.5 * Math.sqrt(5 / PI) * (3 * v[2] * v[2] - 1), B * v[1] * v[2], 0.5 * B * (v[1] * v[1] - v[0] * v[0])];
    }
    let phi = Math.atan2(v[1], v[0]);
    if (phi < 0) phi += 2 * PI;
    const theta = Math.min(Math.acos(v[2]), PI / 2 - HSH_MIN_ELEVATION);
    const cosP = Math.cos(phi), cosT = Math.cos(theta), cosT2 = cosT * cosT, s = Math.sqrt(cosT - cosT2);
    return [1 / Math.sqrt(2 * PI),
            Math.sqrt(6 / PI) * (cosP * s), Math.sqrt(3 / (2 * PI)) * (-1 + 2 * cosT), Math.sqrt(6 / PI) * (s * Math.sin(phi)),
            Math.sqrt(30 / PI) * (Math.cos(2 * phi) * (-cosT + cosT2)), Math.sqrt(30 / PI) * (cosP * (-1 + 2 * cosT) * s),
            Math.sqrt(5 / (2 * PI)) * (1 - 6 * cosT + 6 * cosT2), Math.sqrt(30 / PI) * ((-1 + 2 * cosT) * s * Math.sin(phi)),
            Math.sqrt(30 / PI) * ((-cosT + cosT2) * Math.sin(2 * phi))];
  }

  // OpenLIME's adaptive RBF over the capture lights: epsilon = 8 / (exp(-2d)-weighted mean
  // distance), weights exp(-epsilon d^2) normalised to sum 1.
  function rbfWeights(info, v) {
    const n = info.ndimensions, dist = new Float64Array(n);
    let num = 0, den = 0;
    for (let i = 0; i < n; ++i) {
      const dx = info.lights[3 * i] - v[0], dy = info.lights[3 * i + 1] - v[1], dz = info.lights[3 * i + 2] - v[2];
      dist[i] = Math.sqrt(dx * dx + dy * dy + dz * dz);
      const w = Math.exp(-2 * dist[i]);
      num += dist[i] * w, den += w;
    }
    const epsilon = 8 / (num / den);
    const weights = new Float64Array(n);
    let total = 0;
    for (let i = 0; i < n; ++i) total += weights[i] = Math.exp(-epsilon * dist[i] * dist[i]);
    for (let i = 0; i < n; ++i) weights[i] /= total;
    return weights;
  }

  // Bilinear: the light's octahedral-like coordinates on the resolution x resolution grid.
  function bilinearWeights(info, v) {
    const res = info.resolution, s = Math.abs(v[0]) + Math.abs(v[1]) + Math.abs(v[2]);
    const x = ((v[0] + v[1]) / s + 1) / 2 * (res - 1), y = ((v[1] - v[0]) / s + 1) / 2 * (res - 1);
    const sx = Math.min(res - 2, Math.max(0, Math.floor(x))), sy = Math.min(res - 2, Math.max(0, Math.floor(y)));
    const dx = x - sx, dy = y - sy;
    const weights = new Float64Array(res * res);
    weights[sx + sy * res] += (1 - dx) * (1 - dy);
    weights[sx + 1 + sy * res] += dx * (1 - dy);
    weights[sx + (sy + 1) * res] += (1 - dx) * dy;
    weights[sx + 1 + (sy + 1) * res] += dx * dy;
    return weights;
  }

  // The shader's `base` uniform for light v: vec3 per term (ptm/hsh/sh: the term's weight in all
  // three), or per PCA plane + 1 (rbf/bilinear: the basis combined over the light's weights).
  function lightWeights(info, v) {
    if (info.type === "ptm" || info.type === "hsh" || info.type === "sh") {
      const b = termWeights(info.type, v), out = new Float32Array(3 * (3 * info.njpegs + 1));
      for (let t = 0; t < info.terms; ++t) out[3 * t] = out[3 * t + 1] = out[3 * t + 2] = b[t];
      return out;
    }
    const w = info.type === "rbf" ? rbfWeights(info, v) : bilinearWeights(info, v);
    const out = new Float32Array(3 * (3 * info.njpegs + 1));  // padded planes weigh 0
    for (let p = 0; p <= info.nplanes; ++p)
      for (let k = 0; k < 3; ++k) {
        let sum = 0;
        for (let l = 0; l < info.ndimensions; ++l)
          if (w[l]) sum += w[l] * info.basis[(p * info.ndimensions + l) * 3 + k];
        out[3 * p + k] = sum;
      }
    return out;
  }

  // GLSL of render(base): the colour at v_texcoord for the weights `base`, per colorspace.
  function renderSource(info) {
    const n = info.njpegs;
    const deq = (j) => `(texture(plane${j}, v_texcoord).xyz - bias[${j}]) * scale[${j}]`;
    let s = "vec3 render(vec3 base[NP1]) {\n";
    if (info.colorspace === "rgb") {
      s += "  vec3 rgb = vec3(0.0);\n";
      for (let j = 0; j < n; ++j) s += `  rgb += base[${j}] * ${deq(j)};\n`;
      return s + "  return rgb;\n}\n";
    }
    if (info.colorspace === "lrgb") {
      s += "  float l = 0.0;\n  vec3 r;\n";
      for (let j = 1, k = 0; j < n; ++j, k += 3)
        s += `  r = ${deq(j)};\n  l += base[${k}].x * r.x + base[${k + 1}].x * r.y + base[${k + 2}].x * r.z;\n`;
      return s + `  return l * ${deq(0)};\n}\n`;
    }
    s += "  vec3 c = base[0];\n  vec3 r;\n";
    for (let j = 0; j < n; ++j) {
      s += `  r = ${deq(j)};\n`;
      if (info.colorspace === "mrgb")
        s += `  c += base[${3 * j + 1}] * r.x + base[${3 * j + 2}] * r.y + base[${3 * j + 3}] * r.z;\n`;
      else if (j < info.yccplanes[0])  // OpenLIME: the first yccplanes[0] JPEGs feed Y, Cb, Cr one each
        s += `  c.x += base[${3 * j + 1}].x * r.x;\n  c.y += base[${3 * j + 2}].y * r.y;\n  c.z += base[${3 * j + 3}].z * r.z;\n`;
      else  // the rest feed Y alone
        s += `  c.x += base[${3 * j + 1}].x * r.x + base[${3 * j + 2}].x * r.y + base[${3 * j + 3}].x * r.z;\n`;
    }
    if (info.colorspace === "mycc")
      s += "  vec3 rgb;\n  rgb.g = c.r + c.b / 2.0;\n  rgb.b = c.r - c.b / 2.0 - c.g / 2.0;\n  rgb.r = rgb.b + c.g;\n  return rgb;\n}\n";
    else
      s += "  return c;\n}\n";
    return s;
  }

  // The fragment shader for a folder and a mode. Light mode shows clamp(render(base)): OpenLIME
  // linearises it with pow 2.2 and its canvas applies pow 1/2.2, which cancel. The other modes
  // are linear values that OpenLIME's canvas shows through pow(c, 1/2.2); so does this one.
  function fragmentSource(info, mode) {
    let s = "#version 300 es\nprecision highp float;\nprecision highp int;\n";
    const estimated = mode !== "default" && !info.normals;  // normals from three relit images
    s += `#define NP1 ${3 * info.njpegs + 1}\n#define NJ ${info.njpegs}\n`;
    s += "in vec2 v_texcoord;\nout vec4 outColor;\n";
    for (let j = 0; j < info.njpegs; ++j) s += `uniform sampler2D plane${j};\n`;
    if (mode !== "default" && info.normals) s += "uniform sampler2D normals;\n";
    s += "uniform vec3 light;\nuniform float specularExp;\n";
    s += "uniform vec3 bias[NJ];\nuniform vec3 scale[NJ];\nuniform vec3 base[NP1];\n";
    if (estimated) s += "uniform vec3 base1[NP1];\nuniform vec3 base2[NP1];\n";
    s += "const mat3 T = mat3(8.1650e-01, 4.7140e-01, 4.7140e-01, -8.1650e-01, 4.7140e-01, 4.7140e-01,\n" +
         "                    -1.6222e-08, -9.4281e-01, 4.7140e-01);\n";
    s += renderSource(info);
    s += "vec3 shown(vec3 linear) { return pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)); }\n";
    s += "void main() {\n";
    if (mode === "default") {
      s += "  outColor = vec4(clamp(render(base), 0.0, 1.0), 1.0);\n}\n";
      return s;
    }
    if (!estimated)
      s += "  vec3 normal = normalize(texture(normals, v_texcoord).xyz * 2.0 - 1.0);\n";
    else
      s += "  vec3 normal = normalize(T * vec3(dot(render(base), vec3(1.0)), dot(render(base1), vec3(1.0)),\n" +
           "                                   dot(render(base2), vec3(1.0))));\n";
    if (mode === "normals") s += "  outColor = vec4(shown((normal + 1.0) * 0.5), 1.0);\n";
    else if (mode === "diffuse" && (info.colorspace === "rgb" || info.colorspace === "lrgb"))
      // OpenLIME multiplies the first JPEG's texels, as stored, by n.l (and shows them unchanged).
      s += "  outColor = vec4(clamp(dot(light, normal) * texture(plane0, v_texcoord).xyz, 0.0, 1.0), 1.0);\n";
    else if (mode === "diffuse" || mode === "gray-diffuse") s += "  outColor = vec4(shown(vec3(dot(light, normal))), 1.0);\n";
    else s += "  outColor = vec4(shown(vec3(pow(max(dot(light, normal), 0.0), specularExp))), 1.0);\n";
    return s + "}\n";
  }

  // Every uniform but the samplers, for light v (x, y, z on the hemisphere).
  function uniforms(info, v) {
    const u = { light: v, base: lightWeights(info, v), bias: new Float32Array(info.bias), scale: new Float32Array(info.scale) };
    // The normals of a folder without a normals plane come from relighting at three fixed lights.
    if (!info.normals) u.normalBases = NORMAL_LIGHTS.map((l) => lightWeights(info, l));
    return u;
  }

  // The tile pyramid as OpenLIME counts it: level 0 one tile, level nlevels - 1 full size, each
  // coarser level floor-halved; a tile at level l covers tilesize * 2^(nlevels - 1 - l) image
  // pixels; tiles are numbered level by level, row by row (the tarzoom index order).
  function pyramid(width, height, tilesize, nlevels) {
    if (!Number.isInteger(tilesize) || tilesize < 1 || tilesize > 65536) throw new Error("tile size " + tilesize + " is not an integer in 1..65536");
    const fromSize = Math.ceil(Math.log2(Math.max(width, height) / tilesize)) + 1;
    const levels = [];
    const count = nlevels === undefined ? Math.max(1, fromSize) : nlevels;
    if (!Number.isInteger(count) || count < 1 || count > 40) throw new Error("nlevels " + nlevels + " is not an integer in 1..40");
    let w = width, h = height, first = 0;
    for (let l = count - 1; l >= 0; --l) {
      levels[l] = { width: w, height: h, cols: Math.ceil(w / tilesize), rows: Math.ceil(h / tilesize),
                    side: tilesize * 2 ** (count - 1 - l) };
      w >>>= 1, h >>>= 1;
    }
    for (const level of levels) level.first = first, first += level.cols * level.rows;
    return { tilesize, nlevels: count, levels, tileCount: first };
  }

  // Which level OpenLIME draws at zoom z (screen pixels per image pixel): the coarsest whose
  // pixels are no larger than the screen's, i.e. 2^-(levels below the finest) >= z, capped.
  function levelForZoom(pyr, zoom) {
    const below = Math.max(0, Math.min(Math.floor(-Math.log2(zoom)), pyr.nlevels - 1));
    return pyr.nlevels - 1 - below;
  }

  // The tiles of `level` that intersect the image rectangle [x0, x1) x [y0, y1) (image pixels).
  function tilesInRect(pyr, level, x0, y0, x1, y1) {
    const L = pyr.levels[level], side = L.side, out = [];
    const cx0 = Math.max(0, Math.floor(x0 / side)), cy0 = Math.max(0, Math.floor(y0 / side));
    const cx1 = Math.min(L.cols, Math.ceil(x1 / side)), cy1 = Math.min(L.rows, Math.ceil(y1 / side));
    for (let y = cy0; y < cy1; ++y)
      for (let x = cx0; x < cx1; ++x) out.push({ level, x, y, index: L.first + y * L.cols + x });
    return out;
  }

  const api = { TYPES, COLORSPACES, LAYOUTS, MODES, parseInfo, hemisphereLight, lightWeights, fragmentSource,
                uniforms, pyramid, levelForZoom, tilesInRect, NORMAL_LIGHTS };
  if (typeof module === "object" && module.exports) module.exports = api;
  else root.PtmWebRti = api;
})(this);
