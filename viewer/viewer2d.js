// SPDX-License-Identifier: Apache-2.0
// The 2D mode of the ptmkit viewer: a published web RTI folder (info.json + JPEG planes in the
// image, deepzoom, tarzoom or itarzoom layout) shown flat, with pan, zoom and the light, tiles
// fetched on demand (only the tiles of the current level that are in view). Shading, tile
// addressing and levels follow OpenLIME (see webrti.js). URL parameters: see viewer/README.md.
// The page sets document.body.dataset.ready = "1" once the first view's tiles are drawn
// (dataset.error on failure); window.ptmViewer2d exposes the view and the light to scripts.
(function () {
  "use strict";
  const W = window.PtmWebRti;
  const MAX_PARALLEL = 6;      // tile fetches in flight
  const MAX_CACHED = 384;      // tiles kept (each holds one texture per plane)
  const MAX_ZOOM = 16;

  function warn(text) {
    console.warn(text);
    const m = document.getElementById("message");
    m.hidden = false;
    m.textContent += (m.textContent ? "\n" : "") + text;
  }

  function readState() {
    const q = new URLSearchParams(location.search), s = {};
    const numbers = (name) => {
      const text = q.get(name);
      if (text === null) return null;
      const v = text.split(",").map(Number);
      if (v.some((x) => !Number.isFinite(x))) { warn(name + "=" + text + " is not a list of numbers; ignored"); return null; }
      return v;
    };
    const light = numbers("light");
    s.light = W.hemisphereLight(0, 0);
    if (light && (light.length === 2 || light.length === 3)) {
      const len = light.length === 3 ? Math.hypot(...light) : 0;
      s.light = light.length === 3 && len > 0 && light[2] >= 0 ? light.map((x) => x / len) : W.hemisphereLight(light[0], light[1]);
    } else if (light) warn("light: expected x,y or x,y,z; using 0,0,1");
    s.mode = q.get("mode") || "default";
    if (s.mode === "light") s.mode = "default";
    if (!W.MODES.includes(s.mode)) warn("mode=" + s.mode + " is not one of " + W.MODES.join(", ")), s.mode = "default";
    const exp = numbers("exp");
    s.exponent = exp && exp.length === 1 && exp[0] >= 0 && exp[0] <= 1000 ? exp[0] : 10;
    const zoom = q.get("zoom");
    s.zoom = null;  // fit
    if (zoom !== null && zoom !== "fit") {
      const z = Number(zoom);
      if (Number.isFinite(z) && z > 0 && z <= MAX_ZOOM) s.zoom = z;
      else warn("zoom=" + zoom + " is not a number in (0, " + MAX_ZOOM + "]; fitting the image");
    }
    const center = numbers("center");
    s.center = center && center.length === 2 ? center : null;
    s.layout = q.get("layout") || window.PTM_WEB_LAYOUT || "image";
    if (!W.LAYOUTS.includes(s.layout)) throw new Error("layout=" + s.layout + " is not one of " + W.LAYOUTS.join(", "));
    s.src = q.get("src") || "info.json";
    s.ui = q.get("ui") !== "0";
    return s;
  }

  async function fetchOk(url, options) {
    const r = await fetch(url, options);
    if (!r.ok) throw new Error(url + ": HTTP " + r.status);
    return r;
  }

  // ---- layouts: where each tile's planes are ----------------------------------------------

  function nonNegativeInt(v, what) {
    if (!Number.isInteger(v) || v < 0) throw new Error(what + " must be a non-negative integer");
    return v;
  }

  // A raster source per layout: { pyramid, overlap, fetchTile(tile) -> [Blob per raster] }.
  async function openLayout(layout, base, names, info) {
    if (layout === "image") {
      return {
        pyramid: W.pyramid(info.width, info.height, Math.max(info.width, info.height), 1), overlap: 0,
        fetchTile: () => Promise.all(names.map(async (n) => (await fetchOk(base + n + ".jpg")).blob())),
      };
    }
    if (layout === "deepzoom") {
      const url = base + names[0] + ".dzi";
      const doc = new DOMParser().parseFromString(await (await fetchOk(url)).text(), "text/xml").documentElement;
      const size = doc.getElementsByTagName("Size")[0];
      const tilesize = parseInt(doc.getAttribute("TileSize")), overlap = parseInt(doc.getAttribute("Overlap") || "0");
      const width = parseInt(size && size.getAttribute("Width")), height = parseInt(size && size.getAttribute("Height"));
      const suffix = doc.getAttribute("Format") || "jpg";
      if (!(width === info.width && height === info.height))
        throw new Error(url + ": Size " + width + "x" + height + " is not info.json's " + info.width + "x" + info.height);
      nonNegativeInt(overlap, url + ": Overlap");
      const pyramid = W.pyramid(width, height, tilesize);
      return {
        pyramid, overlap,
        fetchTile: (t) => Promise.all(names.map(async (n) =>
          (await fetchOk(base + n + "_files/" + t.level + "/" + t.x + "_" + t.y + "." + suffix)).blob())),
      };
    }
    const indexes = layout === "tarzoom" ? names.map((n) => base + n + ".tzi") : [base + "planes.tzi"];
    const tzi = await Promise.all(indexes.map(async (url) => {
      const j = await (await fetchOk(url)).json();
      if (j.width !== info.width || j.height !== info.height)
        throw new Error(url + ": width/height " + j.width + "x" + j.height + " are not info.json's");
      const pyramid = W.pyramid(j.width, j.height, j.tilesize, j.nlevels);
      const stride = layout === "itarzoom" ? j.stride : 1;
      if (layout === "itarzoom" && stride !== names.length)
        throw new Error(url + ": stride " + j.stride + " is not the " + names.length + " planes");
      const offsets = j.offsets;
      if (!Array.isArray(offsets) || offsets.length !== pyramid.tileCount * stride + 1)
        throw new Error(url + ": offsets: " + (offsets && offsets.length) + " entries, expected " + (pyramid.tileCount * stride + 1));
      for (let i = 0; i < offsets.length; ++i)
        if (!Number.isInteger(offsets[i]) || offsets[i] < 0 || (i && offsets[i] < offsets[i - 1]))
          throw new Error(url + ": offsets[" + i + "] is negative, not an integer or decreasing");
      return { url: url.slice(0, -4) + ".tzb", pyramid, offsets, stride, overlap: j.overlap || 0 };
    }));
    const range = async (url, start, end) => {
      if (end <= start) throw new Error(url + ": empty tile");
      const r = await fetchOk(url, { headers: { Range: "bytes=" + start + "-" + (end - 1) } });
      const blob = await r.blob();
      if (r.status !== 206 && blob.size !== end - start)
        throw new Error(url + ": the server ignored the byte range (tarzoom needs a server that honours Range)");
      if (blob.size !== end - start) throw new Error(url + ": " + blob.size + " bytes for a tile of " + (end - start));
      return blob;
    };
    return {
      pyramid: tzi[0].pyramid, overlap: tzi[0].overlap,
      fetchTile: async (t) => {
        if (layout === "tarzoom") return Promise.all(tzi.map((z) => range(z.url, z.offsets[t.index], z.offsets[t.index + 1])));
        const z = tzi[0], i = t.index * z.stride, start = z.offsets[i];
        const all = await range(z.url, start, z.offsets[i + z.stride]);
        return names.map((_, k) => all.slice(z.offsets[i + k] - start, z.offsets[i + k + 1] - start, "image/jpeg"));
      },
    };
  }

  // ---- GL -----------------------------------------------------------------------------------

  const VERTEX = `#version 300 es
uniform vec4 rect;  // x0, y0, x1, y1 in clip space
uniform vec4 tex;   // u0, v0, u1, v1
out vec2 v_texcoord;
void main() {
  vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1);
  v_texcoord = mix(tex.xy, tex.zw, corner);
  gl_Position = vec4(mix(rect.xy, rect.zw, corner), 0.0, 1.0);
}`;

  function compile(gl, type, source) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("shader: " + gl.getShaderInfoLog(s) + "\n" + source);
    return s;
  }
  function program(gl, fragment) {
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fragment));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(p));
    const u = {};
    for (let i = 0, n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS); i < n; ++i) {
      const name = gl.getActiveUniform(p, i).name.replace(/\[0\]$/, "");
      u[name] = gl.getUniformLocation(p, name);
    }
    return { program: p, u };
  }

  async function decode(blob) {
    // No colour management or premultiplication: the bytes are coefficients, not colours.
    return createImageBitmap(blob, { colorSpaceConversion: "none", premultiplyAlpha: "none" });
  }

  class Viewer2d {
    constructor(canvas, info, source, names, state) {
      this.canvas = canvas, this.info = info, this.source = source, this.names = names, this.state = state;
      const gl = canvas.getContext("webgl2", { antialias: false, preserveDrawingBuffer: true });
      if (!gl) throw new Error("this browser has no WebGL2");
      this.gl = gl;
      this.maxTexture = gl.getParameter(gl.MAX_TEXTURE_SIZE);
      const pyr = source.pyramid, finest = pyr.levels[pyr.nlevels - 1];
      if (pyr.tilesize > this.maxTexture && pyr.nlevels === 1)
        throw new Error("the image (" + finest.width + "x" + finest.height + ") exceeds this GPU's texture size " +
                        this.maxTexture + "; publish it tiled (--layout deepzoom|tarzoom|itarzoom)");
      this.vao = gl.createVertexArray();
      this.tiles = new Map();   // index -> { tile, textures, used, state: "loading"|"ready"|"failed" }
      this.queue = [];
      this.inFlight = 0;
      this.requests = 0;        // tile fetches started (each fetches every plane of a tile)
      this.dirty = true;
      this.idleWaiters = [];
      this.setMode(state.mode);
      this.resize();
      if (!state.center) state.center = [info.width / 2, info.height / 2];
      if (state.zoom === null) this.fit();
    }

    setMode(mode) {
      if (!W.MODES.includes(mode)) throw new Error("unknown mode " + mode);
      this.state.mode = mode;
      if (this.prog) this.gl.deleteProgram(this.prog.program);
      this.prog = program(this.gl, W.fragmentSource(this.info, mode));
      this.uniforms = null;
      this.dirty = true;
    }
    setLight(x, y, z) {
      if (z === undefined) this.state.light = W.hemisphereLight(x, y);
      else {
        const len = Math.hypot(x, y, z);
        if (!(len > 0)) throw new Error("setLight: the light must be a non-zero direction");
        this.state.light = [x / len, y / len, Math.max(0, z / len)];
      }
      this.uniforms = null;
      this.dirty = true;
    }
    setExponent(e) { this.state.exponent = e, this.dirty = true; }

    fit() {
      const c = this.canvas;
      this.state.zoom = Math.min(c.width / this.info.width, c.height / this.info.height);
      this.state.center = [this.info.width / 2, this.info.height / 2];
      this.dirty = true;
    }
    // Zoom by `factor` keeping the image point under canvas pixel (px, py) in place.
    zoomAt(factor, px, py) {
      const s = this.state, v = this.view();
      const z = Math.min(MAX_ZOOM, Math.max(this.minZoom(), s.zoom * factor));
      const ix = (px - v.left) / v.zoom, iy = (py - v.top) / v.zoom;
      s.center = [ix + (this.canvas.width / 2 - px) / z, iy + (this.canvas.height / 2 - py) / z];
      s.zoom = z;
      this.dirty = true;
    }
    minZoom() {
      return Math.min(1, 0.25 * Math.min(this.canvas.width / this.info.width, this.canvas.height / this.info.height));
    }
    // Shows image point `center` at the canvas centre at `zoom` (canvas pixels per image pixel).
    setView(zoom, center) {
      if (!(zoom > 0 && zoom <= MAX_ZOOM)) throw new Error("setView: zoom " + zoom + " is outside (0, " + MAX_ZOOM + "]");
      this.state.zoom = zoom, this.state.center = [center[0], center[1]];
      this.dirty = true;
    }
    // Resolves after the next frame that drew every tile of the view (for scripts and tests).
    idle() {
      this.dirty = true;
      return new Promise((resolve) => this.idleWaiters.push(resolve));
    }
    pan(dx, dy) {
      const s = this.state;
      s.center = [s.center[0] - dx / s.zoom, s.center[1] - dy / s.zoom];
      this.dirty = true;
    }

    // Where the image lies on the canvas: canvas pixel = left + zoom * image pixel. The offsets
    // are whole canvas pixels, so at zoom 1 canvas pixels are image pixels exactly.
    view() {
      const s = this.state, c = this.canvas;
      return { left: Math.round(c.width / 2 - s.center[0] * s.zoom), top: Math.round(c.height / 2 - s.center[1] * s.zoom),
               zoom: s.zoom, width: c.width, height: c.height };
    }
    level() { return W.levelForZoom(this.source.pyramid, this.state.zoom); }
    // The tiles of the current level in view, nearest to the centre first.
    neededTiles() {
      const v = this.view(), level = this.level();
      const x0 = -v.left / v.zoom, y0 = -v.top / v.zoom, x1 = (v.width - v.left) / v.zoom, y1 = (v.height - v.top) / v.zoom;
      const tiles = W.tilesInRect(this.source.pyramid, level, x0, y0, x1, y1);
      const side = this.source.pyramid.levels[level].side, cx = (x0 + x1) / 2 / side - 0.5, cy = (y0 + y1) / 2 / side - 0.5;
      return tiles.sort((a, b) => Math.abs(a.x - cx) + Math.abs(a.y - cy) - Math.abs(b.x - cx) - Math.abs(b.y - cy));
    }

    resize() {
      const c = this.canvas, dpr = window.devicePixelRatio || 1;
      const w = Math.max(1, Math.round(c.clientWidth * dpr)), h = Math.max(1, Math.round(c.clientHeight * dpr));
      if (c.width !== w || c.height !== h) c.width = w, c.height = h, this.dirty = true;
    }

    // Asks for the missing tiles of the view; drops queued tiles that left it.
    update() {
      const needed = this.neededTiles(), now = performance.now();
      this.queue = needed.filter((t) => !this.tiles.has(t.index));
      for (const t of needed) if (this.tiles.has(t.index)) this.tiles.get(t.index).used = now;
      this.pump();
      return needed;
    }
    pump() {
      while (this.inFlight < MAX_PARALLEL && this.queue.length) {
        const tile = this.queue.shift(), entry = { tile, textures: null, used: performance.now(), state: "loading" };
        this.tiles.set(tile.index, entry);
        this.inFlight++, this.requests++;
        this.load(entry).catch((e) => {
          entry.state = "failed";
          warn("tile " + tile.level + "/" + tile.x + "_" + tile.y + ": " + e.message);
        }).finally(() => {
          this.inFlight--;
          this.dirty = true;
          this.pump();
        });
      }
    }
    async load(entry) {
      const blobs = await this.source.fetchTile(entry.tile);
      const bitmaps = await Promise.all(blobs.map(decode));
      const gl = this.gl;
      gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
      gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
      entry.size = [bitmaps[0].width, bitmaps[0].height];
      entry.textures = bitmaps.map((bmp, i) => {
        if (bmp.width !== entry.size[0] || bmp.height !== entry.size[1])
          throw new Error(this.names[i] + " is " + bmp.width + "x" + bmp.height + ", " + this.names[0] + " " + entry.size.join("x"));
        const t = gl.createTexture();
        gl.bindTexture(gl.TEXTURE_2D, t);
        gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB8, gl.RGB, gl.UNSIGNED_BYTE, bmp);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
        bmp.close();
        return t;
      });
      entry.state = "ready";
      this.evict();
    }
    evict() {
      if (this.tiles.size <= MAX_CACHED) return;
      const ready = [...this.tiles.values()].filter((e) => e.state !== "loading").sort((a, b) => a.used - b.used);
      for (const e of ready.slice(0, this.tiles.size - MAX_CACHED)) {
        if (e.textures) e.textures.forEach((t) => this.gl.deleteTexture(t));
        this.tiles.delete(e.tile.index);
      }
    }

    setUniforms() {
      const gl = this.gl, u = this.prog.u;
      if (!this.uniforms) this.uniforms = W.uniforms(this.info, this.state.light);
      const values = this.uniforms;
      gl.uniform3fv(u.light, values.light);
      gl.uniform3fv(u.base, values.base);
      gl.uniform3fv(u.bias, values.bias);
      gl.uniform3fv(u.scale, values.scale);
      // Estimated normals: `base` too holds the first of the three lights (as in OpenLIME, whose
      // other modes do not use the light's weights).
      if (u.base1) gl.uniform3fv(u.base, values.normalBases[0]), gl.uniform3fv(u.base1, values.normalBases[1]),
                   gl.uniform3fv(u.base2, values.normalBases[2]);
      if (u.specularExp) gl.uniform1f(u.specularExp, this.state.exponent);
      for (let j = 0; j < this.names.length; ++j) {
        const name = j < this.info.njpegs ? "plane" + j : "normals";
        if (u[name]) gl.uniform1i(u[name], j);
      }
    }

    render() {
      const gl = this.gl, v = this.view(), pyr = this.source.pyramid;
      gl.viewport(0, 0, v.width, v.height);
      gl.clearColor(0.12, 0.12, 0.13, 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
      gl.useProgram(this.prog.program);
      gl.bindVertexArray(this.vao);
      this.setUniforms();
      // Coarse levels first: finer tiles, where loaded, cover them.
      const entries = [...this.tiles.values()].filter((e) => e.state === "ready").sort((a, b) => a.tile.level - b.tile.level);
      const over = this.source.overlap;
      for (const e of entries) {
        const t = e.tile, L = pyr.levels[t.level], side = L.side;
        const x0 = t.x * side, y0 = t.y * side, x1 = Math.min(x0 + side, this.info.width), y1 = Math.min(y0 + side, this.info.height);
        const px0 = v.left + x0 * v.zoom, px1 = v.left + x1 * v.zoom, py0 = v.top + y0 * v.zoom, py1 = v.top + y1 * v.zoom;
        if (px1 <= 0 || py1 <= 0 || px0 >= v.width || py0 >= v.height) continue;
        // The tile's image holds its pixels plus `overlap` neighbouring pixels on inner sides.
        const [iw, ih] = e.size;
        const u0 = (t.x > 0 ? over : 0) / iw, u1 = 1 - (t.x < L.cols - 1 ? over : 0) / iw;
        const v0 = (t.y > 0 ? over : 0) / ih, v1 = 1 - (t.y < L.rows - 1 ? over : 0) / ih;
        gl.uniform4f(this.prog.u.rect, px0 / v.width * 2 - 1, 1 - py0 / v.height * 2, px1 / v.width * 2 - 1, 1 - py1 / v.height * 2);
        gl.uniform4f(this.prog.u.tex, u0, v0, u1, v1);
        e.textures.forEach((tex, j) => { gl.activeTexture(gl.TEXTURE0 + j); gl.bindTexture(gl.TEXTURE_2D, tex); });
        gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      }
      gl.bindVertexArray(null);
      this.dirty = false;
    }
  }

  // ---- user interface -------------------------------------------------------------------------

  function buildUi(viewer) {
    const canvas = viewer.canvas, widget = document.getElementById("light-widget");
    const dpr = () => window.devicePixelRatio || 1;
    document.getElementById("overlay").hidden = false;
    const modeSelect = document.getElementById("mode"), expInput = document.getElementById("exp");
    modeSelect.value = viewer.state.mode;
    expInput.value = viewer.state.exponent;
    modeSelect.onchange = () => viewer.setMode(modeSelect.value);
    expInput.oninput = () => { const e = Number(expInput.value); if (e >= 0 && e <= 1000) viewer.setExponent(e); };
    document.getElementById("zoom-in").onclick = () => viewer.zoomAt(2, canvas.width / 2, canvas.height / 2);
    document.getElementById("zoom-out").onclick = () => viewer.zoomAt(0.5, canvas.width / 2, canvas.height / 2);
    document.getElementById("zoom-fit").onclick = () => viewer.fit();
    document.getElementById("zoom-1").onclick = () => viewer.zoomAt(1 / viewer.state.zoom, canvas.width / 2, canvas.height / 2);
    const text = document.getElementById("light-text");
    viewer.onFrame = () => {
      const l = viewer.state.light;
      text.textContent = "light " + l.map((x) => x.toFixed(3)).join(", ") + " · zoom " + viewer.state.zoom.toFixed(3) +
                         " · level " + viewer.level() + "/" + (viewer.source.pyramid.nlevels - 1);
      const g = widget.getContext("2d"), r = widget.width / 2 - 4;
      g.clearRect(0, 0, widget.width, widget.height);
      g.strokeStyle = "#aaa", g.beginPath(), g.arc(widget.width / 2, widget.height / 2, r, 0, 2 * Math.PI), g.stroke();
      g.fillStyle = "#ffd34d", g.beginPath();
      g.arc(widget.width / 2 + l[0] * r, widget.height / 2 - l[1] * r, 5, 0, 2 * Math.PI), g.fill();
    };
    // The light from a point of an element: its centre the zenith, its inscribed disc the horizon.
    const lightFrom = (element, event, radius) => {
      const b = element.getBoundingClientRect();
      viewer.setLight((event.clientX - b.left - b.width / 2) / radius, -(event.clientY - b.top - b.height / 2) / radius);
    };
    let drag = null;
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("pointerdown", (e) => {
      canvas.setPointerCapture(e.pointerId);
      drag = { light: e.shiftKey || e.button === 2, x: e.clientX, y: e.clientY };
      if (drag.light) lightFrom(canvas, e, Math.min(canvas.clientWidth, canvas.clientHeight) / 2);
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      if (drag.light) lightFrom(canvas, e, Math.min(canvas.clientWidth, canvas.clientHeight) / 2);
      else viewer.pan((e.clientX - drag.x) * dpr(), (e.clientY - drag.y) * dpr()), drag.x = e.clientX, drag.y = e.clientY;
    });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const b = canvas.getBoundingClientRect();
      viewer.zoomAt(Math.pow(2, -e.deltaY / 300), (e.clientX - b.left) * dpr(), (e.clientY - b.top) * dpr());
    }, { passive: false });
    canvas.addEventListener("dblclick", (e) => {
      const b = canvas.getBoundingClientRect();
      viewer.zoomAt(2, (e.clientX - b.left) * dpr(), (e.clientY - b.top) * dpr());
    });
    let widgetDrag = false;
    widget.addEventListener("pointerdown", (e) => { widgetDrag = true, widget.setPointerCapture(e.pointerId), lightFrom(widget, e, widget.clientWidth / 2 - 4); });
    widget.addEventListener("pointermove", (e) => { if (widgetDrag) lightFrom(widget, e, widget.clientWidth / 2 - 4); });
    widget.addEventListener("pointerup", () => { widgetDrag = false; });
    document.getElementById("info").textContent = viewer.info.type + " " + viewer.info.colorspace + " · " +
      viewer.info.width + "×" + viewer.info.height + " · " + viewer.state.layout;
  }

  function failPage(error) {
    console.error(error);
    const m = document.getElementById("message");
    m.hidden = false;
    m.textContent = String(error.message || error);
    document.body.dataset.error = error.message || String(error);
  }

  async function main() {
    const state = readState();
    const infoUrl = new URL(state.src, location.href).href, base = infoUrl.slice(0, infoUrl.lastIndexOf("/") + 1);
    const info = W.parseInfo(await (await fetchOk(infoUrl)).json());
    const names = [];
    for (let j = 0; j < info.njpegs; ++j) names.push("plane_" + j);
    // A folder's normals plane is a raster like the others (itarzoom interleaves it in every tile).
    if (info.normals) names.push("normals");
    const source = await openLayout(state.layout, base, names, info);
    const canvas = document.getElementById("canvas");
    const viewer = new Viewer2d(canvas, info, source, names, state);
    window.ptmViewer2d = viewer;
    if (state.ui) buildUi(viewer);
    window.addEventListener("resize", () => viewer.resize());
    const t0 = performance.now();
    let ready = false;
    function frame() {
      viewer.resize();
      if (viewer.dirty) {
        const needed = viewer.update();
        viewer.render();
        if (viewer.onFrame) viewer.onFrame();
        const pending = needed.filter((t) => { const e = viewer.tiles.get(t.index); return !e || e.state === "loading"; }).length;
        document.body.dataset.pending = String(pending);
        if (pending === 0 && !ready) {
          ready = true;
          document.body.dataset.loadMs = (performance.now() - t0).toFixed(1);
          document.body.dataset.ready = "1";
        }
        if (pending === 0) viewer.idleWaiters.splice(0).forEach((resolve) => resolve());
      }
      requestAnimationFrame(frame);
    }
    requestAnimationFrame(frame);
  }

  main().catch(failPage);
})();
