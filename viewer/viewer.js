// SPDX-License-Identifier: Apache-2.0
// The PTM viewer: loads the coefficient textures written by `ptmkit view` (a PTM or an HSH .rti),
// relights them in a WebGL2 fragment shader and maps them on a plane, sphere, cylinder or torus. Plain WebGL2, no
// framework, no network: everything comes from this folder. URL parameters (all optional):
//   light=x,y,z  object=plane|sphere|cylinder|torus  mode=default|diffuse-gain|specular|normals
//   repeat=N  view=flat  split=F (0..1, the PTM's share of the canvas; the rest shows the
//   conventional texture)  bake=x,y,z (the conventional texture's light)  rotate=yaw,pitch
//   (degrees)  animate=1  gain= kd= ks= exp= (mode parameters)  maxtex=N (cap the texture size)
//   compare=material (right of the split: the PTM's PBR maps shaded by material.js, not the
//   conventional texture)
// The page sets document.body.dataset.ready = "1" after its first frame (dataset.error on failure).
(function () {
  "use strict";

  const MODES = ["default", "diffuse-gain", "specular", "normals"];
  const { makeMesh, objects: OBJECTS } = window.PtmMeshes;
  const { decodePng } = window.PtmPng;
  const shaders = window.PtmShaders;

  // ---- state from the URL ------------------------------------------------------------------

  const warnings = [];
  function warn(text) {
    warnings.push(text);
    console.warn("ptm viewer: " + text);
  }

  function parseVector(text, name, fallback) {
    const v = text.split(",").map(Number);
    const len = Math.hypot(...v);
    if (v.length !== 3 || !v.every(Number.isFinite) || len === 0) {
      warn(name + "=" + text + " is not a non-zero x,y,z direction; using " + fallback.join(","));
      return fallback;
    }
    return v.map((c) => c / len);
  }

  function parseNumber(text, name, fallback, min, max, integer) {
    const v = Number(text);
    if (!Number.isFinite(v) || v < min || v > max || (integer && !Number.isInteger(v))) {
      warn(name + "=" + text + " must be " + (integer ? "an integer" : "a number") + " in " + min + ".." + max +
           "; using " + fallback);
      return fallback;
    }
    return v;
  }

  function parseChoice(text, name, choices, fallback) {
    if (choices.includes(text)) return text;
    warn(name + "=" + text + " is not one of " + choices.join(", ") + "; using " + fallback);
    return fallback;
  }

  // Tilts that show each object's shape (the torus its hole) from the front camera.
  function defaultRotation(object) {
    return { torus: [0, 55], cylinder: [0, 15] }[object] || [0, 0];
  }

  function readState() {
    const q = new URLSearchParams(location.search);
    const get = (name, parse) => (q.has(name) ? parse(q.get(name)) : undefined);
    const s = {
      light: [0, 0, 1], bake: [0, 0, 1], object: "sphere", mode: "default", repeat: 1, flat: false, split: 1,
      rotate: [0, 0], animate: false, gain: 2, kd: 0.4, ks: 0.7, exponent: 75, maxTexture: Infinity,
    };
    s.light = get("light", (t) => parseVector(t, "light", s.light)) ?? s.light;
    s.bake = get("bake", (t) => parseVector(t, "bake", s.bake)) ?? s.bake;
    s.object = get("object", (t) => parseChoice(t, "object", OBJECTS, s.object)) ?? s.object;
    s.mode = get("mode", (t) => parseChoice(t, "mode", MODES, s.mode)) ?? s.mode;
    s.repeat = get("repeat", (t) => parseNumber(t, "repeat", 1, 1, 64, true)) ?? s.repeat;
    s.flat = get("view", (t) => parseChoice(t, "view", ["flat", "3d"], "3d") === "flat") ?? false;
    s.split = get("split", (t) => parseNumber(t, "split", 1, 0, 1, false)) ?? s.split;
    s.compare = get("compare", (t) => parseChoice(t, "compare", ["conventional", "material"], "conventional")) ??
                "conventional";
    s.animate = get("animate", (t) => t === "1" || t === "true") ?? false;
    s.gain = get("gain", (t) => parseNumber(t, "gain", 2, 0, 100, false)) ?? s.gain;
    s.kd = get("kd", (t) => parseNumber(t, "kd", 0.4, 0, 10, false)) ?? s.kd;
    s.ks = get("ks", (t) => parseNumber(t, "ks", 0.7, 0, 10, false)) ?? s.ks;
    s.exponent = get("exp", (t) => parseNumber(t, "exp", 75, 0, 10000, false)) ?? s.exponent;
    s.maxTexture = get("maxtex", (t) => parseNumber(t, "maxtex", Infinity, 1, 1 << 16, true)) ?? s.maxTexture;
    const rot = get("rotate", (t) => t.split(",").map(Number));
    if (rot) {
      if (rot.length === 2 && rot.every(Number.isFinite)) s.rotate = rot;
      else warn("rotate=" + q.get("rotate") + " is not yaw,pitch in degrees");
    } else {
      s.rotate = defaultRotation(s.object);
    }
    return s;
  }

  // ---- textures ----------------------------------------------------------------------------

  // Halves an interleaved image (box filter; odd sizes clamp at the edge). Used for the GPU's
  // texture size limit and for the normals' mip levels.
  function halve(img) {
    const { width: w, height: h, channels: c, data } = img;
    const nw = Math.max(1, Math.ceil(w / 2)), nh = Math.max(1, Math.ceil(h / 2));
    const out = new data.constructor(nw * nh * c);
    const rounding = data instanceof Float32Array ? 0 : 2;  // integers: round to nearest
    for (let y = 0; y < nh; ++y) {
      const y0 = Math.min(2 * y, h - 1), y1 = Math.min(2 * y + 1, h - 1);
      for (let x = 0; x < nw; ++x) {
        const x0 = Math.min(2 * x, w - 1), x1 = Math.min(2 * x + 1, w - 1);
        for (let k = 0; k < c; ++k) {
          const sum = data[(y0 * w + x0) * c + k] + data[(y0 * w + x1) * c + k] + data[(y1 * w + x0) * c + k] +
                      data[(y1 * w + x1) * c + k];
          out[(y * nw + x) * c + k] = rounding ? (sum + rounding) >> 2 : sum / 4;
        }
      }
    }
    return { width: nw, height: nh, channels: c, data: out };
  }

  function renormalise(img) {
    const d = img.data;
    for (let i = 0; i < d.length; i += 3) {
      const len = Math.hypot(d[i], d[i + 1], d[i + 2]);
      if (len > 0) d[i] /= len, d[i + 1] /= len, d[i + 2] /= len;
    }
    return img;
  }

  async function fetchPng(url) {
    let response;
    try {
      response = await fetch(url);
    } catch (e) {
      const hint = location.protocol === "file:"
        ? " (browsers do not let file:// pages read files: serve the folder, e.g. `ptmkit view FILE.ptm --serve 8080`, or export it with --inline)"
        : "";
      throw new Error("cannot load " + url.slice(0, 64) + hint);
    }
    if (!response.ok) throw new Error("cannot load " + url + ": HTTP " + response.status);
    return decodePng(await response.arrayBuffer(), url.startsWith("data:") ? "inline texture" : url);
  }

  // Loads the coefficient layers (8-bit RGB) and the normals (16-bit RGB -> float unit vectors).
  async function loadTextures(meta) {
    const images = await Promise.all([...meta.layers.map((l) => fetchPng(l.url)), fetchPng(meta.normals.url)]);
    const normalsPng = images.pop();
    const material = meta.material ? await fetchPng(meta.material.url) : null;
    if (material && (material.width !== meta.width || material.height !== meta.height || material.channels !== 4 ||
                     material.bitDepth !== 8))
      throw new Error(meta.material.url + ": expected an 8-bit RGBA " + meta.width + "x" + meta.height + " image");
    images.forEach((img, i) => {
      if (img.width !== meta.width || img.height !== meta.height || img.channels !== 3 || img.bitDepth !== 8)
        throw new Error(meta.layers[i].url + ": expected an 8-bit RGB " + meta.width + "x" + meta.height + " image");
    });
    if (normalsPng.width !== meta.width || normalsPng.height !== meta.height || normalsPng.channels !== 3 ||
        normalsPng.bitDepth !== 16)
      throw new Error(meta.normals.url + ": expected a 16-bit RGB " + meta.width + "x" + meta.height + " image");
    const n = new Float32Array(normalsPng.data.length);
    for (let i = 0; i < n.length; ++i) n[i] = normalsPng.data[i] / 65535 * 2 - 1;
    return { layers: images, normals: { width: meta.width, height: meta.height, channels: 3, data: n }, material };
  }

  // ---- WebGL -------------------------------------------------------------------------------

  function compile(gl, type, source) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("shader: " + gl.getShaderInfoLog(s));
    return s;
  }

  function link(gl, vs, fs) {
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(p));
    const uniforms = {};
    for (let i = 0, n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS); i < n; ++i) {
      const name = gl.getActiveUniform(p, i).name.replace(/\[0\]$/, "");
      uniforms[name] = gl.getUniformLocation(p, name);
    }
    return { program: p, uniforms };
  }

  function uploadCoefficients(gl, layers) {
    const { width, height } = layers[0];
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    const levels = 1 + Math.floor(Math.log2(Math.max(width, height)));
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, levels, gl.RGB8, width, height, layers.length);
    layers.forEach((img, i) =>
      gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, i, width, height, 1, gl.RGB, gl.UNSIGNED_BYTE, img.data));
    // Averaging coefficients averages the functions (they are linear in them): mipmaps are exact
    // pre-filtered PTMs.
    gl.generateMipmap(gl.TEXTURE_2D_ARRAY);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_S, gl.REPEAT);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_T, gl.REPEAT);
    return tex;
  }

  // Float normals: exact RGB32F when the GPU can filter it, else RGB16F (always filterable).
  // Mip levels are built here (float RGB formats cannot be rendered to, so no generateMipmap).
  function uploadNormals(gl, normals) {
    const exact = !!gl.getExtension("OES_texture_float_linear");
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    const levels = 1 + Math.floor(Math.log2(Math.max(normals.width, normals.height)));
    gl.texStorage2D(gl.TEXTURE_2D, levels, exact ? gl.RGB32F : gl.RGB16F, normals.width, normals.height);
    let img = normals;
    for (let level = 0; level < levels; ++level) {
      gl.texSubImage2D(gl.TEXTURE_2D, level, 0, 0, img.width, img.height, gl.RGB, gl.FLOAT, img.data);
      if (level + 1 < levels) img = renormalise(halve(img));
    }
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
    return { tex, exact };
  }

  function uploadMesh(gl, program, mesh) {
    const vao = gl.createVertexArray(), buffers = [];
    gl.bindVertexArray(vao);
    for (const [name, size] of [["position", 3], ["normal", 3], ["tangent", 3], ["bitangent", 3], ["texcoord", 2]]) {
      const loc = gl.getAttribLocation(program, "a_" + name);
      if (loc < 0) continue;
      const buf = gl.createBuffer();
      buffers.push(buf);
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, mesh[name], gl.STATIC_DRAW);
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    }
    const ibuf = gl.createBuffer();
    buffers.push(ibuf);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibuf);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, mesh.index, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    return { vao, buffers, count: mesh.index.length };
  }

  function deleteMesh(gl, mesh) {
    gl.deleteVertexArray(mesh.vao);
    mesh.buffers.forEach((b) => gl.deleteBuffer(b));
  }

  // Column-major 4x4 matrices.
  function multiply(a, b) {
    const out = new Float32Array(16);
    for (let c = 0; c < 4; ++c)
      for (let r = 0; r < 4; ++r)
        for (let k = 0; k < 4; ++k) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
    return out;
  }
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), m = new Float32Array(16);
    m[0] = f / aspect, m[5] = f, m[10] = (far + near) / (near - far), m[11] = -1, m[14] = 2 * far * near / (near - far);
    return m;
  }
  function translation(x, y, z) {
    const m = new Float32Array(16);
    m[0] = m[5] = m[10] = m[15] = 1, m[12] = x, m[13] = y, m[14] = z;
    return m;
  }
  function rotation(yawDeg, pitchDeg) {
    const y = yawDeg * Math.PI / 180, p = pitchDeg * Math.PI / 180;
    const ry = new Float32Array([Math.cos(y), 0, -Math.sin(y), 0, 0, 1, 0, 0, Math.sin(y), 0, Math.cos(y), 0, 0, 0, 0, 1]);
    const rx = new Float32Array([1, 0, 0, 0, 0, Math.cos(p), Math.sin(p), 0, 0, -Math.sin(p), Math.cos(p), 0, 0, 0, 0, 1]);
    return multiply(rx, ry);
  }

  // ---- the viewer --------------------------------------------------------------------------

  const CAMERA = [0, 0, 3.4];

  class Viewer {
    constructor(canvas, meta, textures, state) {
      this.canvas = canvas;
      this.meta = meta;
      this.state = state;
      const gl = canvas.getContext("webgl2", { antialias: !state.flat, preserveDrawingBuffer: state.flat, alpha: false });
      if (!gl) throw new Error("this browser has no WebGL2");
      this.gl = gl;
      gl.disable(gl.DITHER);  // the flat view must write exactly the rounded values

      // Respect the GPU's texture size limit: halve until it fits (with a message).
      const limit = Math.min(gl.getParameter(gl.MAX_TEXTURE_SIZE), state.maxTexture);
      let { layers, normals, material } = textures;
      while (layers[0].width > limit || layers[0].height > limit) {
        layers = layers.map(halve);
        normals = renormalise(halve(normals));
        if (material) material = halve(material);
      }
      this.width = layers[0].width;
      this.height = layers[0].height;
      if (this.width !== meta.width || this.height !== meta.height)
        warn("the PTM is " + meta.width + "x" + meta.height + ", more than the texture limit " + limit +
             " of this GPU: shown downsampled to " + this.width + "x" + this.height);

      this.coeffs = uploadCoefficients(gl, layers);
      const n = uploadNormals(gl, normals);
      this.normals = n.tex;
      this.exactNormals = n.exact;
      const fs = shaders.fragmentSource(meta, state.flat);
      this.program = link(gl, state.flat ? shaders.vertexFlat : shaders.vertex3d, fs);
      // The material view (material.js): the PBR maps shaded on the same object, right of the split.
      if (material && !state.flat) {
        this.materialTex = PtmMaterial.upload(gl, material);
        this.materialProgram = link(gl, shaders.vertex3d, PtmMaterial.fragment);
      } else if (state.compare === "material") {
        warn("compare=material: this file has no material maps (an HSH .rti, or a PTM that reflects no light)");
      }
      if (state.flat) {
        this.emptyVao = gl.createVertexArray();
      } else {
        this.setObject(state.object, state.repeat);
      }
      this.frames = 0;
      this.dirty = true;
    }

    setObject(name, repeat) {
      this.state.object = name;
      this.state.repeat = repeat;
      if (this.mesh) deleteMesh(this.gl, this.mesh);
      const mesh = makeMesh(name, this.meta.width / this.meta.height, repeat);
      this.mesh = uploadMesh(this.gl, this.program.program, mesh);
      if (this.materialMesh) deleteMesh(this.gl, this.materialMesh);
      if (this.materialProgram) this.materialMesh = uploadMesh(this.gl, this.materialProgram.program, mesh);
      this.dirty = true;
    }

    setLight(x, y, z) {
      const len = Math.hypot(x, y, z);
      if (!(len > 0)) throw new Error("setLight: the light must be a non-zero direction");
      this.state.light = [x / len, y / len, z / len];
      this.dirty = true;
    }

    resize() {
      const c = this.canvas, dpr = window.devicePixelRatio || 1;
      if (this.state.flat) {
        // One canvas pixel per PTM pixel per device pixel, at the page's top-left.
        c.width = this.width, c.height = this.height;
        c.style.width = this.width / dpr + "px", c.style.height = this.height / dpr + "px";
      } else {
        const w = Math.max(1, Math.round(c.clientWidth * dpr)), h = Math.max(1, Math.round(c.clientHeight * dpr));
        if (c.width !== w || c.height !== h) c.width = w, c.height = h;
      }
    }

    render() {
      const gl = this.gl, s = this.state, u = this.program.uniforms;
      this.resize();
      gl.viewport(0, 0, this.canvas.width, this.canvas.height);
      gl.clearColor(0.12, 0.12, 0.13, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.useProgram(this.program.program);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.coeffs);
      gl.activeTexture(gl.TEXTURE1);
      gl.bindTexture(gl.TEXTURE_2D, this.normals);
      gl.uniform1i(u.u_coeffs, 0);
      gl.uniform1i(u.u_normals, 1);
      gl.uniform3fv(u.u_mul, this.meta.layers.flatMap((l) => l.mul));
      gl.uniform3fv(u.u_add, this.meta.layers.flatMap((l) => l.add));
      gl.uniform1i(u.u_mode, MODES.indexOf(s.mode));
      gl.uniform1f(u.u_gain, s.gain);
      gl.uniform1f(u.u_kd, s.kd);
      gl.uniform1f(u.u_ks, s.ks);
      gl.uniform1f(u.u_exponent, s.exponent);
      gl.uniform3fv(u.u_light, s.light);
      if (s.flat) {
        gl.bindVertexArray(this.emptyVao);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
      } else {
        const aspect = this.canvas.width / this.canvas.height;
        const viewProj = multiply(perspective(40 * Math.PI / 180, aspect, 0.1, 20),
                                  translation(-CAMERA[0], -CAMERA[1], -CAMERA[2]));
        gl.uniformMatrix4fv(u.u_model, false, rotation(s.rotate[0], s.rotate[1]));
        gl.uniformMatrix4fv(u.u_viewProj, false, viewProj);
        gl.uniform3fv(u.u_camera, CAMERA);
        gl.uniform3fv(u.u_bakeLight, s.bake);
        gl.uniform1f(u.u_split, s.split * this.canvas.width);
        gl.enable(gl.DEPTH_TEST);
        gl.enable(gl.CULL_FACE);
        gl.bindVertexArray(this.mesh.vao);
        gl.drawElements(gl.TRIANGLES, this.mesh.count, gl.UNSIGNED_INT, 0);
        if (s.compare === "material" && this.materialProgram && s.split < 1) this.renderMaterial(viewProj);
      }
      gl.bindVertexArray(null);
      this.frames++;
      this.dirty = false;
    }

    /** The material view over the canvas right of the split (the PTM's fragments stay left of it). */
    renderMaterial(viewProj) {
      const gl = this.gl, s = this.state, u = this.materialProgram.uniforms;
      const x0 = Math.round(s.split * this.canvas.width);
      gl.enable(gl.SCISSOR_TEST);
      gl.scissor(x0, 0, this.canvas.width - x0, this.canvas.height);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.useProgram(this.materialProgram.program);
      gl.activeTexture(gl.TEXTURE1);
      gl.bindTexture(gl.TEXTURE_2D, this.normals);
      gl.activeTexture(gl.TEXTURE2);
      gl.bindTexture(gl.TEXTURE_2D, this.materialTex);
      gl.uniform1i(u.u_normals, 1);
      gl.uniform1i(u.u_material, 2);
      gl.uniform3fv(u.u_light, s.light);
      gl.uniform3fv(u.u_camera, CAMERA);
      gl.uniformMatrix4fv(u.u_model, false, rotation(s.rotate[0], s.rotate[1]));
      gl.uniformMatrix4fv(u.u_viewProj, false, viewProj);
      gl.bindVertexArray(this.materialMesh.vao);
      gl.drawElements(gl.TRIANGLES, this.materialMesh.count, gl.UNSIGNED_INT, 0);
      gl.disable(gl.SCISSOR_TEST);
    }

    /** Renders `count` frames back to back, waiting for each; returns milliseconds per frame. */
    measureFrames(count) {
      const gl = this.gl, pixel = new Uint8Array(4);
      // Reading a pixel back waits until the frame is really drawn (finish() may return early).
      const sync = () => gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      this.render();
      sync();
      const t0 = performance.now();
      for (let i = 0; i < count; ++i) {
        this.render();
        sync();
      }
      return (performance.now() - t0) / count;
    }
  }

  // ---- user interface (not in the flat view) -----------------------------------------------

  function lightFromDisc(x, y) {
    // A point of the unit disc is the light's (x, y); outside it, the light lies on the horizon.
    const r = Math.hypot(x, y);
    if (r >= 1) return [x / r, y / r, 0];
    return [x, y, Math.sqrt(1 - r * r)];
  }

  function buildUi(viewer) {
    const s = viewer.state;
    const $ = (id) => document.getElementById(id);
    $("overlay").hidden = false;
    const widget = $("light-widget"), ctx = widget.getContext("2d");

    function drawWidget() {
      const w = widget.width, r = w / 2 - 6, c = w / 2;
      ctx.clearRect(0, 0, w, w);
      ctx.strokeStyle = "#bbb";
      ctx.fillStyle = "rgba(40,40,44,0.8)";
      ctx.beginPath();
      ctx.arc(c, c, r, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
      const [lx, ly, lz] = s.light;
      ctx.fillStyle = lz >= 0 ? "#ffd54a" : "#a05a00";
      ctx.beginPath();
      ctx.arc(c + lx * r, c - ly * r, 6, 0, 2 * Math.PI);
      ctx.fill();
      $("light-text").textContent = "light " + s.light.map((v) => v.toFixed(3)).join(", ");
    }

    function dragLight(element, event) {
      const rect = element.getBoundingClientRect();
      // The widget's disc leaves a 6 px margin; on the canvas, half its shorter side is the horizon.
      const r = element === widget ? rect.width / 2 - 6 : Math.min(rect.width, rect.height) / 2;
      const x = (event.clientX - rect.left - rect.width / 2) / r, y = -(event.clientY - rect.top - rect.height / 2) / r;
      viewer.setLight(...lightFromDisc(x, y));
    }

    for (const element of [viewer.canvas, widget]) {
      let mode = null, last = null;
      element.addEventListener("contextmenu", (e) => e.preventDefault());
      element.addEventListener("pointerdown", (e) => {
        element.setPointerCapture(e.pointerId);
        mode = element === viewer.canvas && (e.shiftKey || e.button === 2) ? "rotate" : "light";
        last = [e.clientX, e.clientY];
        if (mode === "light") dragLight(element, e);
      });
      element.addEventListener("pointermove", (e) => {
        if (!mode) return;
        if (mode === "light") {
          dragLight(element, e);
        } else {
          s.rotate = [s.rotate[0] + (e.clientX - last[0]) * 0.5, Math.max(-90, Math.min(90, s.rotate[1] + (e.clientY - last[1]) * 0.5))];
          viewer.dirty = true;
        }
        last = [e.clientX, e.clientY];
      });
      element.addEventListener("pointerup", () => (mode = null));
    }

    const object = $("object"), mode = $("mode"), repeat = $("repeat"), split = $("split"), animate = $("animate");
    object.value = s.object;
    mode.value = s.mode;
    repeat.value = s.repeat;
    split.value = Math.round(s.split * 100);
    animate.checked = s.animate;
    object.onchange = () => {
      s.rotate = defaultRotation(object.value);
      viewer.setObject(object.value, s.repeat);
    };
    repeat.onchange = () => {
      const n = Math.round(Number(repeat.value));
      if (n >= 1 && n <= 64) viewer.setObject(s.object, n);
    };
    mode.onchange = () => ((s.mode = mode.value), (viewer.dirty = true));
    split.oninput = () => ((s.split = Number(split.value) / 100), (viewer.dirty = true));
    animate.onchange = () => (s.animate = animate.checked);
    for (const [id, key] of [["gain", "gain"], ["ks", "ks"], ["exp", "exponent"]]) {
      const input = $(id);
      input.value = s[key];
      input.oninput = () => {
        const v = Number(input.value);
        if (Number.isFinite(v) && v >= 0) (s[key] = v), (viewer.dirty = true);
      };
    }
    $("bake").onclick = () => ((s.bake = s.light.slice()), (viewer.dirty = true));
    const m = viewer.meta;
    const kind = m.kind === "hsh" ? "HSH order " + Math.sqrt(m.terms) + ", " + m.bands + (m.bands === 1 ? " band" : " bands")
                                  : m.kind.toUpperCase();
    $("info").textContent = m.source + ": " + m.width + "x" + m.height + " " + kind +
      (viewer.exactNormals ? "" : " (half-float normals)");
    // The material view (compare=material) replaces the conventional texture right of the divider.
    if (s.compare === "material" && viewer.materialProgram) $("divider").lastElementChild.textContent = "material";
    return { drawWidget, divider: $("divider") };
  }

  // ---- start -------------------------------------------------------------------------------

  function fail(error) {
    console.error("ptm viewer: " + error.message);
    const m = document.getElementById("message");
    m.hidden = false;
    m.textContent = error.message;
    document.body.dataset.error = error.message;
  }

  async function main() {
    const meta = window.PTM_VIEWER_DATA;
    if (!meta) throw new Error("ptm.js (the PTM's metadata) did not load: is this the folder `ptmkit view` wrote?");
    const state = readState();
    document.body.classList.toggle("flat", state.flat);
    const timings = { start: performance.now() };
    const textures = await loadTextures(meta);
    timings.texturesDecoded = performance.now();
    const canvas = document.getElementById("canvas");
    const viewer = new Viewer(canvas, meta, textures, state);
    timings.uploaded = performance.now();
    window.ptmViewer = viewer;  // for scripts and tests: setLight, measureFrames, state
    const ui = state.flat ? null : buildUi(viewer);
    if (ui && warnings.length) {
      const m = document.getElementById("message");
      m.hidden = false;
      m.textContent = warnings.join("\n");
    }

    let fpsFrames = 0, fpsStart = performance.now();
    function frame(now) {
      if (state.animate) {
        // The light circles at 40 degrees elevation, one turn every 6 seconds.
        const az = now / 6000 * 2 * Math.PI, el = 40 * Math.PI / 180;
        viewer.setLight(Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el));
      }
      const c = viewer.canvas;
      if (!state.flat && (c.width !== Math.round(c.clientWidth * devicePixelRatio) ||
                          c.height !== Math.round(c.clientHeight * devicePixelRatio))) viewer.dirty = true;
      if (viewer.dirty) {
        viewer.render();
        if (ui) {
          ui.drawWidget();
          ui.divider.hidden = state.split >= 1 || state.split <= 0;
          ui.divider.style.left = state.split * 100 + "%";
          fpsFrames++;
          if (now - fpsStart > 1000) {
            document.getElementById("fps").textContent = (fpsFrames * 1000 / (now - fpsStart)).toFixed(0) + " fps";
            fpsFrames = 0, fpsStart = now;
          }
        }
        if (viewer.frames === 1) {
          // The first frame is drawn: mark the page ready once it has been presented.
          requestAnimationFrame(() => {
            timings.firstFrame = performance.now();  // all in ms since navigation start
            document.body.dataset.timings = JSON.stringify(timings);
            document.body.dataset.loadMs = timings.firstFrame.toFixed(1);
            document.body.dataset.ready = "1";
          });
        }
      }
      requestAnimationFrame(frame);
    }
    requestAnimationFrame(frame);
  }

  main().catch(fail);
})();
