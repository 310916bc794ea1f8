// SPDX-License-Identifier: Apache-2.0
// Browser tests of the viewer's 2D mode: web RTI folders (info.json + JPEG planes) served by
// `ptmkit view DIR --serve 0` (the page from memory, the planes from the folder) or, for
// publications, their own index.html from a plain static server; rendered by headless Chromium
// (SwiftShader WebGL2) and driven by playwright-core. Folders: `ptmkit publish` of a synthetic PTM
// in every layout, synthetic tarzoom folders from viewer_web_fixture (one 8192 x 8192), and the
// real relight folders of $PTMKIT_TEST_DATA/web when present. Checked: the first view fetches exactly the tiles it
// shows, and at 1:1 the canvas equals the CPU relighting of the decoded planes with OpenLIME's
// formulas (computed here in float64 from the same JPEG bytes) and, where `ptmkit relight`
// reads web folders, `ptmkit relight` of the folder.
"use strict";
const { test, before, after } = require("node:test");
const assert = require("node:assert/strict");
const { execFileSync, spawn, spawnSync } = require("node:child_process");
const fs = require("node:fs");
const http = require("node:http");
const path = require("node:path");
const { chromium } = require("playwright-core");
const W = require("../webrti.js");

const PTMKIT = process.env.PTMKIT, FIXTURE = process.env.VIEWER_FIXTURE, WEB_FIXTURE = process.env.VIEWER_WEB_FIXTURE;
const WORK = path.join(process.env.VIEWER_WORKDIR, "web"), CHROMIUM = process.env.PTMKIT_CHROMIUM || "/usr/bin/chromium";
const ARTIFACTS = path.join(WORK, "artifacts");
const DATA = process.env.PTMKIT_TEST_DATA || process.env.PTMKIT_TEST_DATA_FALLBACK || "";
const MAX_LEVELS = 2;  // the bound: canvas vs CPU, max abs difference over the visible area
const VIEWPORT = { width: 800, height: 600 };

let browser;
const servers = [];

function serve(dir) {
  return new Promise((resolve, reject) => {
    const proc = spawn(PTMKIT, ["view", dir, "--serve", "0"], { stdio: ["ignore", "pipe", "inherit"] });
    let text = "";
    proc.stdout.on("data", (d) => {
      text += d;
      const m = text.match(/serving (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve(m[1]);
    });
    proc.on("exit", (code) => reject(new Error("ptmkit view --serve exited with " + code + ": " + text)));
    servers.push(proc);
  });
}

// A plain static file server with byte ranges, as common servers have: a publication's own
// index.html must work from any of them (not only from ptmkit view).
function serveStatic(dir) {
  return new Promise((resolve) => {
    const server = http.createServer((req, res) => {
      let file = path.join(dir, decodeURIComponent(new URL(req.url, "http://x").pathname));
      if (file.endsWith("/")) file += "index.html";
      if (!file.startsWith(dir) || !fs.existsSync(file) || !fs.statSync(file).isFile()) return res.writeHead(404).end();
      const size = fs.statSync(file).size, m = /^bytes=(\d+)-(\d*)$/.exec(req.headers.range || "");
      const type = { ".html": "text/html", ".json": "application/json", ".jpg": "image/jpeg" }[path.extname(file)] || "application/octet-stream";
      if (!m) return res.writeHead(200, { "Content-Type": type, "Content-Length": size }), fs.createReadStream(file).pipe(res);
      const start = +m[1], end = m[2] ? Math.min(+m[2], size - 1) : size - 1;
      res.writeHead(206, { "Content-Type": type, "Content-Length": end - start + 1, "Content-Range": `bytes ${start}-${end}/${size}` });
      fs.createReadStream(file, { start, end }).pipe(res);
    });
    server.listen(0, "127.0.0.1", () => resolve("http://127.0.0.1:" + server.address().port + "/"));
    servers.push({ kill: () => server.close() });
  });
}

// Opens `url`, records every request, waits until the view's tiles are drawn.
async function open(url, viewport = VIEWPORT) {
  const page = await browser.newPage({ viewport, deviceScaleFactor: 1 });
  page.errors = [], page.requests = [];
  page.on("console", (m) => { if (m.type() === "error") page.errors.push(m.text()); });
  page.on("pageerror", (e) => page.errors.push(String(e)));
  page.on("request", (r) => page.requests.push({ url: r.url(), range: r.headers().range || "" }));
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.ready === "1" || document.body.dataset.error, null,
                             { timeout: 120000, polling: 50 });
  const error = await page.evaluate(() => document.body.dataset.error);
  assert.equal(error, undefined, "the page reported: " + error);
  return page;
}

function readPpm(file) {
  const bytes = fs.readFileSync(file);
  const head = bytes.subarray(0, 64).toString("latin1").match(/^P6\s+(\d+)\s+(\d+)\s+255\s/);
  assert.ok(head, file + " is not a binary PPM");
  return { width: +head[1], height: +head[2], data: bytes.subarray(head[0].length) };
}

// The tile requests a view should make: one per plane per tile (deepzoom, tarzoom, image), one
// per tile (itarzoom), for the tiles of the view's level that intersect the canvas.
function expectedTiles(info, layout, pyr, view) {
  const level = W.levelForZoom(pyr, view.zoom);
  const tiles = W.tilesInRect(pyr, level, -view.left / view.zoom, -view.top / view.zoom,
                              (view.width - view.left) / view.zoom, (view.height - view.top) / view.zoom);
  const urls = [], names = [];
  for (let j = 0; j < info.njpegs; ++j) names.push("plane_" + j);
  if (info.normals) names.push("normals");
  for (const t of tiles)
    for (const n of names) {
      if (layout === "deepzoom") urls.push(`${n}_files/${t.level}/${t.x}_${t.y}.jpg`);
      else if (layout === "tarzoom") urls.push(`${n}.tzb#${t.index}`);
      else if (layout === "image") urls.push(`${n}.jpg`);
      else if (n === names[0]) urls.push(`planes.tzb#${t.index}`);
    }
  return urls.sort();
}
function tileRequests(requests, base, offsets) {
  const out = [];
  for (const r of requests) {
    const rel = r.url.slice(base.length);
    if (/_files\/|^(plane_\d+|normals)\.jpg$/.test(rel)) out.push(rel);
    else if (/\.tzb$/.test(rel)) {
      const start = Number(r.range.match(/^bytes=(\d+)-/)[1]);
      out.push(rel + "#" + offsets[rel].indexOf(start) / (rel === "planes.tzb" ? offsets.stride : 1));
    }
  }
  return out.sort();
}

// The canvas at 1:1 against the CPU relighting of the planes the page decodes (OpenLIME's light
// weights and dequantisation in float64), over the canvas area the image covers.
async function compareOneToOne(page, tag, cliReference) {
  const result = await page.evaluate(async () => {
    const v = window.ptmViewer2d, view = v.view(), info = v.info, gl = v.gl;
    const out = new Uint8Array(view.width * view.height * 3), mask = new Uint8Array(view.width * view.height);
    const w = window.PtmWebRti.lightWeights(info, v.state.light);
    const cpu = info.colorspace === "rgb" || info.colorspace === "lrgb";  // the PCA ones: ptmkit relight only
    for (const tile of cpu ? v.neededTiles() : []) {
      const blobs = await v.source.fetchTile(tile);
      const planes = [];
      for (const blob of blobs.slice(0, info.njpegs)) {
        const bmp = await createImageBitmap(blob, { colorSpaceConversion: "none", premultiplyAlpha: "none" });
        const c = new OffscreenCanvas(bmp.width, bmp.height), g = c.getContext("2d");
        g.drawImage(bmp, 0, 0);
        planes.push(g.getImageData(0, 0, bmp.width, bmp.height).data);
      }
      const tw = (await createImageBitmap(blobs[0])).width;
      const side = v.source.pyramid.levels[tile.level].side;
      for (let ty = 0; ty * 1 < side; ++ty) {
        const y = view.top + tile.y * side + ty;
        if (tile.y * side + ty >= info.height) break;
        if (y < 0 || y >= view.height) continue;
        for (let tx = 0; tx < side; ++tx) {
          const x = view.left + tile.x * side + tx;
          if (tile.x * side + tx >= info.width) break;
          if (x < 0 || x >= view.width) continue;
          const o = (ty * tw + tx) * 4, rgb = [0, 0, 0];
          const d = (j, k) => (planes[j][o + k] / 255 - info.bias[3 * j + k]) * info.scale[3 * j + k];
          if (info.colorspace === "rgb") {
            for (let j = 0; j < info.njpegs; ++j) for (let k = 0; k < 3; ++k) rgb[k] += w[3 * j + k] * d(j, k);
          } else {  // lrgb
            let l = 0;
            for (let j = 1, t = 0; j < info.njpegs; ++j) for (let k = 0; k < 3; ++k, ++t) l += w[3 * t] * d(j, k);
            for (let k = 0; k < 3; ++k) rgb[k] = l * d(0, k);
          }
          const p = y * view.width + x;
          mask[p] = 1;
          for (let k = 0; k < 3; ++k) out[3 * p + k] = Math.round(Math.min(1, Math.max(0, rgb[k])) * 255);
        }
      }
    }
    const pixels = new Uint8Array(view.width * view.height * 4);
    gl.readPixels(0, 0, view.width, view.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);  // bottom row first
    let max = 0, sum = 0, n = 0;
    for (let y = 0; y < view.height; ++y)
      for (let x = 0; x < view.width; ++x) {
        const p = y * view.width + x;
        if (!mask[p]) continue;
        const g = ((view.height - 1 - y) * view.width + x) * 4;
        for (let k = 0; k < 3; ++k) {
          const diff = Math.abs(pixels[g + k] - out[3 * p + k]);
          max = Math.max(max, diff), sum += diff, ++n;
        }
      }
    let b64 = "";
    const canvasRgb = new Uint8Array(view.width * view.height * 3);
    for (let y = 0; y < view.height; ++y)
      for (let x = 0; x < view.width; ++x)
        for (let k = 0; k < 3; ++k) canvasRgb[(y * view.width + x) * 3 + k] = pixels[((view.height - 1 - y) * view.width + x) * 4 + k];
    for (let i = 0; i < canvasRgb.length; i += 0x8000) b64 += String.fromCharCode(...canvasRgb.subarray(i, i + 0x8000));
    return { cpu, max, mean: sum / Math.max(1, n), covered: n / 3, view, canvas: btoa(b64) };
  });
  if (result.cpu) {
    console.log(`  ${tag}: canvas vs CPU (OpenLIME formulas): max ${result.max}, mean ${result.mean.toFixed(4)} over ${result.covered} pixels`);
    assert.ok(result.covered > 0, tag + ": the image covers no canvas pixel");
    assert.ok(result.max <= MAX_LEVELS, `${tag}: canvas vs CPU max ${result.max} > ${MAX_LEVELS}`);
  } else assert.ok(cliReference, tag + ": a PCA folder needs the ptmkit relight reference");
  if (cliReference) {
    const ref = readPpm(cliReference), v = result.view, canvas = Buffer.from(result.canvas, "base64");
    let max = 0, n = 0;
    for (let y = Math.max(0, v.top); y < Math.min(v.height, v.top + ref.height); ++y)
      for (let x = Math.max(0, v.left); x < Math.min(v.width, v.left + ref.width); ++x)
        for (let k = 0; k < 3; ++k, ++n)
          max = Math.max(max, Math.abs(canvas[(y * v.width + x) * 3 + k] - ref.data[((y - v.top) * ref.width + x - v.left) * 3 + k]));
    console.log(`  ${tag}: canvas vs ptmkit relight: max ${max} over ${n / 3} pixels`);
    assert.ok(n > 0, tag + ": the image covers no canvas pixel");
    assert.ok(max <= MAX_LEVELS, `${tag}: canvas vs ptmkit relight max ${max} > ${MAX_LEVELS}`);
  }
  return result;
}

// `ptmkit relight DIR/info.json` as a PPM, or null (with the reason printed) when this build's
// relight does not read web folders.
function cliRelight(dir, light, tag) {
  const out = path.join(ARTIFACTS, tag + "-cli.ppm");
  const r = spawnSync(PTMKIT, ["relight", path.join(dir, "info.json"), "--light", light.join(","), "-o", out, "--quiet"],
                      { encoding: "utf8" });
  if (r.status === 0) return out;
  console.log(`  ${tag}: SKIPPED the ptmkit relight comparison: ${(r.stderr || "").trim().split("\n")[0]}`);
  return null;
}

const LIGHT = [0.3, 0.4, Math.sqrt(1 - 0.25)];

async function checkFolder(dir, layout, tag, { center, viewport = VIEWPORT, lights = [LIGHT], modes = [], own = false } = {}) {
  const base = own ? await serveStatic(dir) : await serve(dir);
  const info = W.parseInfo(JSON.parse(fs.readFileSync(path.join(dir, "info.json"), "utf8")));
  // The .tzi offsets, to name each range request by its tile.
  const offsets = {};
  if (layout === "tarzoom")
    for (const n of [...Array(info.njpegs).keys()].map((j) => "plane_" + j).concat(info.normals ? ["normals"] : []))
      offsets[`${n}.tzb`] = JSON.parse(fs.readFileSync(path.join(dir, `${n}.tzi`))).offsets;
  if (layout === "itarzoom") {
    const tzi = JSON.parse(fs.readFileSync(path.join(dir, "planes.tzi")));
    offsets["planes.tzb"] = tzi.offsets, offsets.stride = tzi.stride;
  }
  // First view, fitted: exactly the tiles in view at its level.
  const page = await open(base + "?ui=0", viewport);
  const fitted = await page.evaluate(() => window.ptmViewer2d.view());
  const loadMs = await page.evaluate(() => document.body.dataset.loadMs);
  const pyr = await page.evaluate(() => window.ptmViewer2d.source.pyramid);
  const want = expectedTiles(info, layout, pyr, fitted), got = tileRequests(page.requests, base, offsets);
  console.log(`  ${tag}: fitted view (zoom ${fitted.zoom.toFixed(4)}, level ${W.levelForZoom(pyr, fitted.zoom)} of ${pyr.nlevels}): ` +
              `${got.length} tile requests, expected ${want.length}; drawn ${loadMs} ms after the page's script started`);
  assert.deepEqual(got, want, tag + ": the fitted view's tile requests");
  // Then 1:1: the new tiles in view, no others; the pixels at each light.
  const c = center || [info.width / 2, info.height / 2], mark = page.requests.length;
  await page.evaluate(async (c) => { window.ptmViewer2d.setView(1, c); await window.ptmViewer2d.idle(); }, c);
  const view = await page.evaluate(() => window.ptmViewer2d.view());
  const already = new Set(got);  // cached tiles are not fetched again
  const got1 = tileRequests(page.requests.slice(mark), base, offsets);
  const want1 = expectedTiles(info, layout, pyr, view).filter((u) => !already.has(u));
  assert.deepEqual(got1, want1, tag + ": the 1:1 view's tile requests");
  for (const light of lights) {
    await page.evaluate(async (l) => { window.ptmViewer2d.setLight(...l); await window.ptmViewer2d.idle(); }, light);
    const lt = light.map((x) => +x.toFixed(4)).join(",");
    await compareOneToOne(page, `${tag} 1:1 light ${lt}`, cliRelight(dir, light, tag));
  }
  await page.screenshot({ path: path.join(ARTIFACTS, tag + "-1to1.png") });
  // Every mode draws.
  for (const mode of modes) {
    await page.evaluate(async (m) => { window.ptmViewer2d.setMode(m); await window.ptmViewer2d.idle(); }, mode);
    if (mode !== "default") await page.screenshot({ path: path.join(ARTIFACTS, `${tag}-${mode}.png`) });
  }
  assert.deepEqual(page.errors, []);
  await page.close();
  return base;
}

before(async () => {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  browser = await chromium.launch({
    executablePath: CHROMIUM, headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--disable-background-networking", "--disable-component-update", "--no-first-run"],
  });
});

after(async () => {
  for (const s of servers) s.kill("SIGTERM");
  if (browser) await browser.close();
});

function makeFolder(name, w, h, layout, tile = 256) {
  const dir = path.join(WORK, name);
  const stamp = path.join(dir, ".complete");
  if (!fs.existsSync(stamp)) {  // the big folder is kept between runs
    fs.rmSync(dir, { recursive: true, force: true });
    execFileSync(WEB_FIXTURE, [dir, String(w), String(h), layout, String(tile)]);
    fs.writeFileSync(stamp, "");
  }
  return dir;
}

test("light weights: OpenLIME's PTM and HSH terms", () => {
  const ptm = W.lightWeights({ type: "ptm", terms: 6, nplanes: 18, njpegs: 6 }, [0.3, 0.4, 0.866]);
  assert.deepEqual([...ptm.slice(0, 18)].filter((_, i) => i % 3 === 0).map((x) => +x.toFixed(6)), [1, 0.3, 0.4, 0.09, 0.12, 0.16]);
  // HSH at the zenith: only the terms without phi survive; theta is clamped to pi/2 - 0.15.
  const hsh = W.lightWeights({ type: "hsh", terms: 9, nplanes: 27, njpegs: 9 }, [0, 0, 1]);
  assert.ok(Math.abs(hsh[0] - 1 / Math.sqrt(2 * 3.1415)) < 1e-6 && Math.abs(hsh[6] - Math.sqrt(3 / (2 * 3.1415))) < 1e-6);
  assert.ok(Math.abs(hsh[3]) < 1e-7 && Math.abs(hsh[9]) < 1e-7);
  const grazing = W.lightWeights({ type: "hsh", terms: 9, nplanes: 27, njpegs: 9 }, [1, 0, 0]);
  const cosT = Math.cos(3.1415 / 2 - 0.15);
  assert.ok(Math.abs(grazing[6] - Math.sqrt(3 / (2 * 3.1415)) * (2 * cosT - 1)) < 1e-6);
});

test("info.json: bad fields are refused by name", () => {
  const good = { width: 10, height: 10, format: "jpg", type: "ptm", colorspace: "lrgb", nplanes: 9,
                 materials: [{ scale: Array(9).fill(1), bias: Array(9).fill(0) }] };
  assert.equal(W.parseInfo(good).njpegs, 3);
  const twelve = { scale: Array(12).fill(1), bias: Array(12).fill(0) };
  const bad = [[{ width: 1e9 }, /width/], [{ type: "x" }, /type/], [{ nplanes: 0 }, /nplanes/],
               [{ nplanes: 12, materials: [twelve] }, /nplanes: 12 planes do not make a ptm lrgb image/],
               [{ materials: [{ scale: [1], bias: Array(9).fill(0) }] }, /scale/],
               [{ materials: [{ scale: Array(9).fill(NaN), bias: Array(9).fill(0) }] }, /scale/],
               [{ colorspace: "mrgb" }, /colorspace/], [{ type: "rbf" }, /colorspace/]];
  for (const [change, message] of bad) assert.throws(() => W.parseInfo({ ...good, ...change }), message);
  assert.throws(() => W.pyramid(100, 100, 0), /tile size/);
});

// `ptmkit publish` of a synthetic bumpy PTM in LAYOUT (published once per run: the page in it
// is this build's; the PTM is kept between runs).
const publishedThisRun = new Set();
function publish(name, w, h, layout, extra = []) {
  const dir = path.join(WORK, name);
  if (!publishedThisRun.has(name)) {
    const ptm = path.join(WORK, `bumpy-${w}x${h}.ptm`);
    if (!fs.existsSync(ptm)) execFileSync(FIXTURE, ["make", ptm, String(w), String(h), "lrgb"]);
    fs.rmSync(dir, { recursive: true, force: true });
    execFileSync(PTMKIT, ["publish", ptm, "-o", dir, "--layout", layout, "--quiet", ...extra]);
    publishedThisRun.add(name);
  }
  return dir;
}

test("ptmkit publish in every layout: its own index.html from a plain server, first view's tiles, 1:1 pixels", async () => {
  for (const layout of ["deepzoom", "tarzoom", "itarzoom", "image"]) {
    const small = layout === "image";
    // The itarzoom and tarzoom ones with normals (a plane more per tile, interleaved in itarzoom).
    const dir = publish("published-" + layout, small ? 640 : 1500, small ? 480 : 1100, layout,
                        layout.includes("tarzoom") ? ["--normals"] : []);
    assert.ok(fs.existsSync(path.join(dir, "index.html")), "publish wrote index.html");
    await checkFolder(dir, layout, "published-" + layout, {
      own: true, center: small ? undefined : [700.5, 420],
      lights: layout === "tarzoom" ? [LIGHT, [-0.5, 0.1, 0.86]] : [LIGHT], modes: layout === "deepzoom" || layout === "itarzoom" ? W.MODES : [] });
  }
});

test("synthetic tarzoom folder (an independent writer of OpenLIME's layout)", async () => {
  const dir = makeFolder("small-tarzoom", 1500, 1100, "tarzoom");
  await checkFolder(dir, "tarzoom", "fixture-tarzoom", { center: [700.5, 420] });
});

test("every type and colorspace (ptm rgb, hsh lrgb, sh rgb, rbf and bilinear in mrgb and mycc) against ptmkit relight", async () => {
  const root = path.join(WORK, "types");
  if (!fs.existsSync(path.join(root, "rbf_mycc", "info.json"))) execFileSync(WEB_FIXTURE, ["types", root]);
  for (const name of fs.readdirSync(root).sort()) {
    const dir = path.join(root, name);
    // The modes on one folder of each shader family (term bases, PCA bases).
    // The modes and a second light on one folder of each shader family (term bases, PCA bases).
    const family = name === "hsh_lrgb" || name === "rbf_mycc";
    await checkFolder(dir, "image", name, { viewport: { width: 200, height: 150 }, modes: family ? W.MODES : [],
                                            lights: family ? [LIGHT, [-0.55, -0.2, Math.sqrt(1 - 0.55 * 0.55 - 0.04)]] : [LIGHT] });
  }
});

// Long (CTest viewer_browser_long, label long): making the folder takes most of the time.
test("8192 x 8192 tarzoom: opens, fetches only the tiles in view, 1:1 pixels", async (t) => {
  if (!process.env.VIEWER_LONG) {
    t.skip("long: run with VIEWER_LONG=1 (CTest viewer_browser_long)");
    return;
  }
  const dir = makeFolder("big-tarzoom", 8192, 8192, "tarzoom");
  await checkFolder(dir, "tarzoom", "big-tarzoom", { center: [5000, 3000] });
});

test("real relight folders (coin PTM and HSH, image layout)", async (t) => {
  const web = DATA && path.join(DATA, "web");
  if (!web || !fs.existsSync(path.join(web, "coin_ptm", "info.json"))) {
    // CI sets PTMKIT_REQUIRE_DATA=1: there a missing data folder is a failure, not a skip.
    assert.notEqual(process.env.PTMKIT_REQUIRE_DATA, "1", "PTMKIT_REQUIRE_DATA=1 but no $PTMKIT_TEST_DATA/web/coin_ptm");
    t.skip("SKIPPED: no $PTMKIT_TEST_DATA/web/coin_ptm");
    return;
  }
  for (const name of ["coin_ptm", "coin_hsh"]) {
    const dir = path.join(web, name);
    await checkFolder(dir, "image", name, { viewport: { width: 512, height: 512 }, modes: W.MODES,
                                            lights: [LIGHT, [-0.6, -0.3, 0.7416], [0, 0, 1]] });
  }
});

test("interaction: drag pans and fetches the new tiles, wheel zooms, shift-drag moves the light", async () => {
  const dir = publish("published-deepzoom", 1500, 1100, "deepzoom");
  const base = await serve(dir);
  const page = await open(base + "?zoom=1&center=700,500");
  const before = await page.evaluate(() => ({ view: window.ptmViewer2d.view(), light: window.ptmViewer2d.state.light }));
  const count = page.requests.length;
  await page.mouse.move(400, 300), await page.mouse.down(), await page.mouse.move(100, 200, { steps: 5 }), await page.mouse.up();
  await page.evaluate(() => window.ptmViewer2d.idle());
  const panned = await page.evaluate(() => window.ptmViewer2d.view());
  assert.deepEqual([panned.left - before.view.left, panned.top - before.view.top], [-300, -100]);
  assert.ok(page.requests.length > count, "panning right fetched the tiles that came into view");
  await page.keyboard.down("Shift");
  await page.mouse.move(600, 300), await page.mouse.down(), await page.mouse.move(700, 150, { steps: 3 }), await page.mouse.up();
  await page.keyboard.up("Shift");
  const light = await page.evaluate(() => window.ptmViewer2d.state.light);
  // Right and up, beyond the disc: pulled onto the horizon.
  assert.ok(light[0] > 0.85 && light[1] > 0.4 && light[2] < 1e-6, "light " + light);
  await page.mouse.wheel(0, 300);
  await page.evaluate(() => window.ptmViewer2d.idle());
  const zoomed = await page.evaluate(() => window.ptmViewer2d.state.zoom);
  assert.ok(Math.abs(zoomed - 0.5) < 1e-9, "wheel 300 halves the zoom: " + zoomed);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test("ptmkit view DIR writes the same page it serves, and refuses to replace a foreign index.html", async () => {
  const dir = makeFolder("small-itarzoom", 1500, 1100, "itarzoom");
  execFileSync(PTMKIT, ["view", dir, "--quiet"]);
  // The page publish writes is this very page.
  const published = publish("published-itarzoom", 1500, 1100, "itarzoom");
  assert.equal(fs.readFileSync(path.join(published, "index.html"), "utf8"), fs.readFileSync(path.join(dir, "index.html"), "utf8"));
  const written = fs.readFileSync(path.join(dir, "index.html"), "utf8");
  assert.match(written, /window\.PTM_WEB_LAYOUT = "itarzoom"/);
  assert.doesNotMatch(written, /<script src=|https?:\/\//, "self-contained: no external scripts or URLs");
  const base = await serve(dir);
  assert.equal(await (await fetch(base)).text(), written);
  const foreign = path.join(WORK, "foreign"), small = makeFolder("small-image", 640, 480, "image");
  fs.rmSync(foreign, { recursive: true, force: true });
  fs.cpSync(small, foreign, { recursive: true });
  fs.writeFileSync(path.join(foreign, "index.html"), "<html>someone's page</html>");
  const r = spawnSync(PTMKIT, ["view", foreign], { encoding: "utf8" });
  assert.notEqual(r.status, 0);
  assert.match(r.stderr, /index\.html/);
  assert.equal(fs.readFileSync(path.join(foreign, "index.html"), "utf8"), "<html>someone's page</html>");
  // Not a web RTI folder: the core's reader names the file and field.
  const empty = path.join(WORK, "not-a-folder");
  fs.rmSync(empty, { recursive: true, force: true });
  fs.mkdirSync(empty);
  fs.writeFileSync(path.join(empty, "info.json"), '{"width": 5}');
  const bad = spawnSync(PTMKIT, ["view", empty, "--serve", "0"], { encoding: "utf8", timeout: 20000 });
  assert.notEqual(bad.status, 0);
  assert.match(bad.stderr, /info\.json: height/);
});
