// SPDX-License-Identifier: Apache-2.0
// Browser tests of the viewer: the folder `ptmkit view` writes, served by `ptmkit view --serve`,
// rendered by the system's headless Chromium (software WebGL2 through SwiftShader) and driven by
// playwright-core. The flat view is compared with core's CPU relighting (viewer_fixture, which
// calls ptm::relight8 on the same file). Screenshots go to $VIEWER_WORKDIR/artifacts.
// Run through run_browser_tests.sh (CTest: viewer_browser), which sets the environment.
"use strict";
const { test, before, after } = require("node:test");
const assert = require("node:assert/strict");
const { execFileSync, spawn } = require("node:child_process");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { chromium } = require("playwright-core");
const { decodePng } = require("../png.js");

const PTMKIT = process.env.PTMKIT, FIXTURE = process.env.VIEWER_FIXTURE;
const WORK = process.env.VIEWER_WORKDIR, CHROMIUM = process.env.PTMKIT_CHROMIUM || "/usr/bin/chromium";
const ARTIFACTS = path.join(WORK, "artifacts");
const DATA = process.env.PTMKIT_TEST_DATA || process.env.PTMKIT_TEST_DATA_FALLBACK || "";
const TABLET = DATA ? path.join(DATA, "ptm", "tablet1.ptm") : "";
const VASE = DATA ? path.join(DATA, "rti", "vase.rti") : "";

// The flat view must match the CPU's 8-bit output within this many levels (of 255), per channel.
// Both sides compute the same float expressions; what differs is float rounding (GPU vs CPU
// order of operations, normalize, pow) and the float -> unorm8 conversion of the framebuffer, so
// a value lying on a rounding boundary may come out one level apart.
const MAX_LEVELS = 2, MAX_MEAN = 0.05;

let browser;
const servers = [];
const pageErrors = [];

function ptmkitView(ptm, out, extra = []) {
  execFileSync(PTMKIT, ["view", ptm, "--out", out, "--quiet", ...extra], { stdio: "inherit" });
}

// `ptmkit view FILE --serve 0`: resolves to the base URL once the server listens.
function serve(ptm, out) {
  return new Promise((resolve, reject) => {
    const proc = spawn(PTMKIT, ["view", ptm, "--out", out, "--serve", "0"], { stdio: ["ignore", "pipe", "inherit"] });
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

function readPpm(file) {
  const bytes = fs.readFileSync(file);
  const head = bytes.subarray(0, 64).toString("latin1").match(/^P6\s+(\d+)\s+(\d+)\s+255\s/);
  assert.ok(head, file + " is not a binary PPM");
  return { width: +head[1], height: +head[2], data: bytes.subarray(head[0].length) };
}

function toRgb(img) {
  if (img.channels === 3) return img.data;
  const out = new Uint8Array(img.width * img.height * 3);
  for (let i = 0, j = 0; i < out.length; i += 3, j += img.channels) out.set(img.data.subarray(j, j + 3), i);
  return out;
}

function diff(a, b) {
  assert.equal(a.length, b.length);
  let max = 0, sum = 0;
  for (let i = 0; i < a.length; ++i) {
    const d = Math.abs(a[i] - b[i]);
    max = Math.max(max, d), sum += d;
  }
  return { max, mean: sum / a.length };
}

// Opens a page, waits for its first frame, and returns it (console errors fail the test).
async function open(url, viewport = { width: 800, height: 600 }) {
  const page = await browser.newPage({ viewport, deviceScaleFactor: 1 });
  const errors = [], warnings = [];
  page.on("console", (m) => {
    if (m.type() === "error") errors.push(m.text());
    if (m.type() === "warning") warnings.push(m.text());
  });
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.ready === "1" || document.body.dataset.error, null,
                             { timeout: 120000 });
  const error = await page.evaluate(() => document.body.dataset.error);
  assert.equal(error, undefined, "the page reported: " + error);
  page.errors = errors, page.warnings = warnings;
  pageErrors.push({ url, errors });
  return page;
}

async function shot(page, name, clip) {
  const png = await page.screenshot({ path: path.join(ARTIFACTS, name + ".png"), clip });
  const img = await decodePng(png, name);
  return { width: img.width, height: img.height, data: toRgb(img) };
}

// Flat view at `light` in `mode` against the CPU relighting of the same file.
// With `cli` (an array of further options, possibly empty), the reference is
// `ptmkit relight FILE --light ... --mode ... <cli>` itself.
async function compareFlat(base, ptm, tag, light, mode = "default", extra = "", cli = null) {
  const ref = path.join(ARTIFACTS, tag + "-cpu.ppm");
  if (cli)
    execFileSync(PTMKIT, ["relight", ptm, "--light", light.join(","), "--mode", mode, "-o", ref, "--quiet", ...cli]);
  else
    execFileSync(FIXTURE, ["relight", ptm, light.join(","), mode, ref]);
  const cpu = readPpm(ref);
  const page = await open(base + "?view=flat&light=" + light.join(",") + "&mode=" + mode + extra,
                          { width: Math.max(cpu.width, 64), height: Math.max(cpu.height, 64) });
  const layout = await page.evaluate(() => {
    const c = document.getElementById("canvas"), r = c.getBoundingClientRect();
    return { size: [c.width, c.height], box: [r.left, r.top, r.width, r.height],
             overlays: [...document.querySelectorAll("#overlay, #message")].some((e) => !e.hidden) };
  });
  // Exactly the PTM's size, at the top-left, one CSS pixel per PTM pixel, nothing drawn over it.
  assert.deepEqual(layout.size, [cpu.width, cpu.height], "flat canvas size");
  assert.deepEqual(layout.box, [0, 0, cpu.width, cpu.height], "flat canvas placement");
  assert.equal(layout.overlays, false, "no overlays in the flat view");
  const gpu = await shot(page, tag + "-gpu", { x: 0, y: 0, width: cpu.width, height: cpu.height });
  const d = diff(gpu.data, cpu.data);
  console.log(`  ${tag}: light ${light.join(",")} ${mode}: max diff ${d.max}, mean ${d.mean.toFixed(4)} (levels of 255)`);
  assert.deepEqual(page.errors, []);
  await page.close();
  assert.ok(d.max <= MAX_LEVELS && d.mean <= MAX_MEAN, `${tag}: GPU vs CPU max ${d.max}, mean ${d.mean}`);
  return d;
}

const urls = {};
const files = {};

before(async () => {
  fs.rmSync(ARTIFACTS, { recursive: true, force: true });
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  files.bumpy = path.join(WORK, "bumpy.ptm");
  files.rgb = path.join(WORK, "bumpy_rgb.ptm");
  files.big = path.join(WORK, "big.ptm");
  execFileSync(FIXTURE, ["make", files.bumpy, "160", "120", "lrgb"]);
  execFileSync(FIXTURE, ["make", files.rgb, "96", "64", "rgb"]);
  if (!fs.existsSync(files.big)) execFileSync(FIXTURE, ["make", files.big, "1024", "1024", "lrgb"]);
  // HSH .rti: 3 bands of order 3 (9 terms) and 2 (4 terms), and 1-band (gray) images.
  for (const [name, w, h] of [["hsh-3x9", 96, 64], ["hsh-3x4", 80, 56], ["hsh-3x1", 40, 32], ["hsh-1x9", 72, 48],
                              ["hsh-1x4", 64, 40]]) {
    files[name] = path.join(WORK, name + ".rti");
    execFileSync(FIXTURE, ["make", files[name], String(w), String(h), name]);
  }
  urls.bumpy = await serve(files.bumpy, path.join(WORK, "view-bumpy"));
  urls.rgb = await serve(files.rgb, path.join(WORK, "view-rgb"));
  if (TABLET && fs.existsSync(TABLET)) urls.tablet = await serve(TABLET, path.join(WORK, "view-tablet"));
  for (const name of ["hsh-3x9", "hsh-3x4", "hsh-3x1", "hsh-1x9", "hsh-1x4"])
    urls[name] = await serve(files[name], path.join(WORK, "view-" + name));
  if (VASE && fs.existsSync(VASE)) urls.vase = await serve(VASE, path.join(WORK, "view-vase"));
  browser = await chromium.launch({
    executablePath: CHROMIUM, headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--disable-background-networking", "--disable-component-update", "--no-first-run"],
  });  // playwright gives every launch a fresh temporary user-data dir
});

after(async () => {
  if (browser) await browser.close();
  for (const proc of servers) {
    if (proc.exitCode !== null) continue;
    const exited = new Promise((resolve) => proc.once("exit", resolve));
    proc.kill("SIGINT");  // what Ctrl-C sends: the server must stop cleanly
    assert.equal(await exited, 0, "ptmkit view --serve stops with exit code 0 on SIGINT");
  }
});

test("the sphere view loads with no console errors", async () => {
  const page = await open(urls.bumpy + "?object=sphere&light=0.3,0.4,0.87");
  const info = await page.evaluate(() => ({ gl: !!window.ptmViewer.gl, frames: window.ptmViewer.frames }));
  assert.ok(info.gl && info.frames >= 1);
  await shot(page, "sphere-default");
  assert.deepEqual(page.errors, []);
  await page.close();
});

test("flat view matches the CPU relighting at several lights (LRGB)", async () => {
  const lights = [[0, 0, 1], [0.5, 0.3, 0.81], [-0.6, 0.5, 0.62], [0.3, -0.9, 0.2], [0.7, -0.7, -0.14]];
  for (const [i, l] of lights.entries()) await compareFlat(urls.bumpy, files.bumpy, "flat-lrgb-" + i, l);
});

test("flat view matches the CPU in the enhancement modes", async () => {
  await compareFlat(urls.bumpy, files.bumpy, "flat-gain", [0.4, 0.4, 0.82], "diffuse-gain");
  await compareFlat(urls.bumpy, files.bumpy, "flat-specular", [-0.3, 0.2, 0.93], "specular");
  await compareFlat(urls.bumpy, files.bumpy, "flat-normals", [0, 0, 1], "normals");
});

test("flat view matches the CPU for an RGB PTM", async () => {
  for (const [i, l] of [[0.2, 0.1, 0.97], [-0.7, -0.3, 0.65], [0.5, 0.5, 0.707]].entries())
    await compareFlat(urls.rgb, files.rgb, "flat-rgb-" + i, l);
  await compareFlat(urls.rgb, files.rgb, "flat-rgb-specular", [0.3, 0.3, 0.9], "specular");
});

test("flat view matches the CPU on the real tablet (JPEG_LRGB)", { skip: !(TABLET && fs.existsSync(TABLET)) && "tablet1.ptm not present" }, async () => {
  for (const [i, l] of [[0, 0, 1], [-0.5, 0.5, 0.707], [0.8, -0.2, 0.56]].entries())
    await compareFlat(urls.tablet, TABLET, "flat-tablet-" + i, l);
  const page = await open(urls.tablet + "?object=sphere&light=-0.5,0.5,0.707&split=0.5", { width: 640, height: 480 });
  await shot(page, "tablet-sphere-split");
  assert.deepEqual(page.errors, []);
  await page.close();
});

// HSH .rti: the shader's basis and light mapping are the core's (ptm::hshBasis), per-term
// scale and bias come from the file, so the flat view equals the CPU's relighting.
const HSH_LIGHTS = [[0, 0, 1], [0.5, 0.3, 0.81], [-0.6, 0.5, 0.62], [0.3, -0.9, 0.2], [0.7, -0.7, -0.14], [-1, 0, 0]];

test("flat view matches the CPU for HSH .rti (3 bands, order 3, 2 and 1)", async () => {
  for (const [i, l] of HSH_LIGHTS.entries()) await compareFlat(urls["hsh-3x9"], files["hsh-3x9"], "flat-hsh9-" + i, l);
  for (const [i, l] of HSH_LIGHTS.slice(1, 4).entries())
    await compareFlat(urls["hsh-3x4"], files["hsh-3x4"], "flat-hsh4-" + i, l);
  await compareFlat(urls["hsh-3x1"], files["hsh-3x1"], "flat-hsh1", HSH_LIGHTS[2]);
});

test("flat view matches the CPU for 1-band (gray) HSH, its band in R, G and B", async () => {
  for (const name of ["hsh-1x9", "hsh-1x4"]) {
    for (const [i, l] of HSH_LIGHTS.slice(0, 3).entries()) {
      await compareFlat(urls[name], files[name], "flat-" + name + "-" + i, l);
      const img = readPpm(path.join(ARTIFACTS, "flat-" + name + "-" + i + "-cpu.ppm"));
      for (let k = 0; k < img.data.length; k += 3)
        assert.ok(img.data[k] === img.data[k + 1] && img.data[k] === img.data[k + 2], name + ": gray reference");
    }
  }
});

test("flat view matches the CPU in the HSH enhancement modes", async () => {
  for (const name of ["hsh-3x9", "hsh-1x4"]) {
    await compareFlat(urls[name], files[name], "flat-" + name + "-gain", [0.4, 0.4, 0.82], "diffuse-gain");
    await compareFlat(urls[name], files[name], "flat-" + name + "-gain3", [-0.5, 0.2, 0.84], "diffuse-gain", "&gain=3",
                      ["--gain", "3"]);
    await compareFlat(urls[name], files[name], "flat-" + name + "-specular-params", [0.2, -0.3, 0.93], "specular",
                      "&kd=0.6&ks=0.5&exp=20", ["--kd", "0.6", "--ks", "0.5", "--exponent", "20"]);
    await compareFlat(urls[name], files[name], "flat-" + name + "-specular", [-0.3, 0.2, 0.93], "specular");
    await compareFlat(urls[name], files[name], "flat-" + name + "-normals", [0, 0, 1], "normals");
  }
});

test("flat view matches `ptmkit relight` on the real vase.rti", { skip: !(VASE && fs.existsSync(VASE)) && "vase.rti not present" }, async () => {
  for (const [i, l] of [[0, 0, 1], [-0.5, 0.5, 0.707], [0.8, -0.2, 0.56]].entries())
    await compareFlat(urls.vase, VASE, "flat-vase-" + i, l, "default", "", []);
  await compareFlat(urls.vase, VASE, "flat-vase-specular", [0.3, 0.4, 0.87], "specular", "", []);
  await compareFlat(urls.vase, VASE, "flat-vase-gain", [0.3, 0.4, 0.87], "diffuse-gain", "", []);
  const page = await open(urls.vase + "?object=cylinder&light=-0.5,0.5,0.707&split=0.5", { width: 640, height: 480 });
  await shot(page, "vase-cylinder-split");
  assert.deepEqual(page.errors, []);
  await page.close();
});

test("HSH renders on every object, with repeat and each mode", async () => {
  const cases = [];
  for (const object of ["plane", "sphere", "cylinder", "torus"]) cases.push(["hsh-3x9", object, "default"]);
  for (const mode of ["diffuse-gain", "specular", "normals"]) cases.push(["hsh-3x9", "torus", mode]);
  cases.push(["hsh-1x4", "sphere", "specular"], ["hsh-1x4", "cylinder", "default"]);
  for (const [name, object, mode] of cases) {
    const page = await open(urls[name] + `?object=${object}&repeat=2&mode=${mode}&light=0.4,0.5,0.77&split=0.7`,
                            { width: 320, height: 240 });
    const img = await shot(page, `${name}-${object}-${mode}`);
    const mean = bandMean(img, 0.4, 0.6);
    assert.ok(mean > 10, `${name} on the ${object} in ${mode} is drawn (mean ${mean})`);
    assert.deepEqual(page.errors, []);
    await page.close();
  }
  // The light moves the relief on a curved object: two lights give different pictures.
  const a = await open(urls["hsh-3x9"] + "?object=sphere&light=0.8,0,0.6", { width: 400, height: 400 });
  const b = await open(urls["hsh-3x9"] + "?object=sphere&light=-0.8,0,0.6", { width: 400, height: 400 });
  const d = diff((await shot(a, "hsh-sphere-right")).data, (await shot(b, "hsh-sphere-left")).data);
  assert.ok(d.mean > 2, "the HSH sphere answers the light (mean change " + d.mean + ")");
  await a.close();
  await b.close();
});

test("dragging moves the light and changes the image", async () => {
  const page = await open(urls.bumpy + "?object=sphere&light=0,0,1", { width: 640, height: 480 });
  const before = await shot(page, "drag-before");
  // From right of the centre to the upper right: points the panel does not cover.
  const [from, to] = [[420, 260], [480, 150]];
  for (const [x, y] of [from, to])
    assert.equal(await page.evaluate(([x, y]) => document.elementFromPoint(x, y).id, [x, y]), "canvas");
  await page.mouse.move(...from);
  await page.mouse.down();
  await page.mouse.move(...to, { steps: 6 });
  await page.mouse.up();
  await page.waitForFunction(() => !window.ptmViewer.dirty);
  const light = await page.evaluate(() => window.ptmViewer.state.light);
  // The canvas centre is the zenith, its half height the horizon: (480-320)/240, (240-150)/240.
  assert.ok(Math.abs(light[0] - 0.667) < 0.02 && Math.abs(light[1] - 0.375) < 0.02, "light follows the drag: " + light);
  const afterDrag = await shot(page, "drag-after");
  const d = diff(before.data, afterDrag.data);
  console.log(`  drag: light now ${light.map((v) => v.toFixed(2))}, mean image change ${d.mean.toFixed(2)} levels`);
  assert.ok(d.mean > 1, "the image changed");
  assert.deepEqual(page.errors, []);
  await page.close();
});

// Mean brightness of a vertical band of the canvas (fractions of its width).
function bandMean(img, x0, x1) {
  let sum = 0, n = 0;
  for (let y = Math.floor(img.height * 0.3); y < img.height * 0.7; ++y)
    for (let x = Math.floor(img.width * x0); x < img.width * x1; ++x, ++n)
      for (let c = 0; c < 3; ++c) sum += img.data[(y * img.width + x) * 3 + c];
  return sum / n / 3;
}

test("curved objects light each fragment in its tangent frame", async () => {
  // Light from the right: in its own frame the sphere's right side sees it overhead, its left
  // side at a grazing angle; from the left, the reverse. Each band keeps its texture, so only
  // the local light changes its brightness (one global light direction would treat both alike).
  const right = await open(urls.bumpy + "?object=sphere&light=0.8,0,0.6", { width: 600, height: 600 });
  const imgR = await shot(right, "sphere-light-right");
  const left = await open(urls.bumpy + "?object=sphere&light=-0.8,0,0.6", { width: 600, height: 600 });
  const imgL = await shot(left, "sphere-light-left");
  const bands = (img) => [bandMean(img, 0.2, 0.35), bandMean(img, 0.65, 0.8)];
  const r = bands(imgR), l = bands(imgL);
  console.log(`  sphere bands (left, right): light right ${r.map((v) => v.toFixed(1))}, light left ${l.map((v) => v.toFixed(1))}`);
  assert.ok(r[1] > 1.2 * l[1] && l[0] > 1.2 * r[0], "each side is brighter when the light faces it");
  await right.close();
  await left.close();
});

test("the sphere differs from the conventional texture, and the split view shows both", async () => {
  const q = "?object=sphere&light=-0.6,0.5,0.62&bake=0,0,1";
  const ptmPage = await open(urls.bumpy + q + "&split=1", { width: 640, height: 480 });
  const conventional = await open(urls.bumpy + q + "&split=0", { width: 640, height: 480 });
  const split = await open(urls.bumpy + q + "&split=0.5", { width: 640, height: 480 });
  const a = await shot(ptmPage, "sphere-ptm"), b = await shot(conventional, "sphere-conventional");
  const s = await shot(split, "sphere-split");
  const d = diff(a.data, b.data);
  console.log(`  sphere PTM vs conventional texture: mean diff ${d.mean.toFixed(2)}, max ${d.max}`);
  assert.ok(d.mean > 2, "relit PTM and baked texture differ");
  // Left of the divider the split view is the PTM, right of it the conventional texture.
  const row = (img, y, x0, x1) => img.data.subarray((y * img.width + x0) * 3, (y * img.width + x1) * 3);
  const y = 240;
  assert.equal(diff(row(s, y, 0, 318), row(a, y, 0, 318)).max, 0);
  assert.equal(diff(row(s, y, 322, 640), row(b, y, 322, 640)).max, 0);
  for (const p of [ptmPage, conventional, split]) assert.deepEqual(p.errors, []), await p.close();
});

test("compare=material shades the PTM's PBR maps right of the split", async () => {
  // material.js: base colour, roughness (material.png) and the normals on the same sphere. Left of
  // the divider the PTM, right of it the material, each exactly as in its own full view; the
  // material is lit in each fragment's tangent frame like the PTM.
  const q = "?object=sphere&compare=material";
  const ptmPage = await open(urls.bumpy + q + "&light=-0.6,0.5,0.62&split=1", { width: 640, height: 480 });
  const matPage = await open(urls.bumpy + q + "&light=-0.6,0.5,0.62&split=0", { width: 640, height: 480 });
  const split = await open(urls.bumpy + q + "&light=-0.6,0.5,0.62&split=0.5", { width: 640, height: 480 });
  const a = await shot(ptmPage, "material-ptm"), m = await shot(matPage, "material-pbr");
  const s = await shot(split, "material-split");
  const row = (img, y, x0, x1) => img.data.subarray((y * img.width + x0) * 3, (y * img.width + x1) * 3);
  assert.equal(diff(row(s, 240, 0, 318), row(a, 240, 0, 318)).max, 0);
  assert.equal(diff(row(s, 240, 322, 640), row(m, 240, 322, 640)).max, 0);
  const d = diff(a.data, m.data);
  console.log(`  sphere PTM vs its material: mean diff ${d.mean.toFixed(2)}, max ${d.max}`);
  assert.ok(d.mean > 0.5, "the material has its own shading");
  const right = await open(urls.bumpy + q + "&light=0.8,0,0.6&split=0", { width: 600, height: 600 });
  const left = await open(urls.bumpy + q + "&light=-0.8,0,0.6&split=0", { width: 600, height: 600 });
  const imgR = await shot(right, "material-light-right"), imgL = await shot(left, "material-light-left");
  const bands = (img) => [bandMean(img, 0.2, 0.35), bandMean(img, 0.65, 0.8)];
  const r = bands(imgR), l = bands(imgL);
  console.log(`  material bands (left, right): light right ${r.map((v) => v.toFixed(1))}, light left ${l.map((v) => v.toFixed(1))}`);
  assert.ok(r[1] > 1.2 * l[1] && l[0] > 1.2 * r[0], "each side is brighter when the light faces it");
  for (const p of [ptmPage, matPage, split, right, left]) assert.deepEqual(p.errors, []), await p.close();
});

test("every object renders, with repeat and each mode", async () => {
  for (const object of ["plane", "cylinder", "torus"]) {
    for (const mode of ["default", "specular"]) {
      const page = await open(urls.bumpy + `?object=${object}&repeat=3&mode=${mode}&light=0.4,0.5,0.77`, { width: 480, height: 360 });
      const img = await shot(page, `${object}-${mode}`);
      const mean = bandMean(img, 0.4, 0.6);
      assert.ok(mean > 10, `${object} ${mode} is drawn (mean ${mean})`);
      assert.deepEqual(page.errors, []);
      await page.close();
    }
  }
  const animated = await open(urls.rgb + "?object=torus&animate=1&mode=diffuse-gain", { width: 480, height: 360 });
  const l0 = await animated.evaluate(() => window.ptmViewer.state.light.slice());
  await animated.waitForTimeout(300);
  const l1 = await animated.evaluate(() => window.ptmViewer.state.light.slice());
  assert.notDeepEqual(l0, l1, "the animation moves the light");
  assert.deepEqual(animated.errors, []);
  await animated.close();
});

test("textures beyond the GPU limit are downsampled with a message", async () => {
  const page = await open(urls.bumpy + "?view=flat&maxtex=64");
  const size = await page.evaluate(() => [document.getElementById("canvas").width, document.getElementById("canvas").height]);
  assert.deepEqual(size, [40, 30]);  // 160x120 halved until both sides fit in 64
  assert.ok(page.warnings.some((w) => /texture limit 64/.test(w)), "warned: " + page.warnings);
  await shot(page, "flat-downsampled", { x: 0, y: 0, width: 40, height: 30 });
  await page.close();
});

test("an --inline export works from file:// with no server", async () => {
  const dir = path.join(WORK, "view-inline");
  ptmkitView(files.bumpy, dir, ["--inline"]);
  assert.ok(!fs.existsSync(path.join(dir, "coeff0.png")) || fs.statSync(path.join(dir, "ptm.js")).size > 10000);
  const light = [0.2, -0.4, 0.89];
  const ref = path.join(ARTIFACTS, "inline-cpu.ppm");
  execFileSync(FIXTURE, ["relight", files.bumpy, light.join(","), "default", ref]);
  const cpu = readPpm(ref);
  const page = await open("file://" + dir + "/index.html?view=flat&light=" + light.join(","));
  const gpu = await shot(page, "inline-flat", { x: 0, y: 0, width: cpu.width, height: cpu.height });
  const d = diff(gpu.data, cpu.data);
  assert.ok(d.max <= MAX_LEVELS, "inline flat view matches the CPU: max " + d.max);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test("speed: a 1024x1024 PTM on the sphere at 1024x768", async () => {
  const base = await serve(files.big, path.join(WORK, "view-big"));
  const t0 = Date.now();
  const page = await open(base + "?object=sphere&light=0.4,0.5,0.77", { width: 1024, height: 768 });
  const wall = Date.now() - t0;
  const loadMs = Number(await page.evaluate(() => document.body.dataset.loadMs));
  const stages = JSON.parse(await page.evaluate(() => document.body.dataset.timings));
  const frameMs = await page.evaluate(() => window.ptmViewer.measureFrames(10));
  const canvas = await page.evaluate(() => [window.ptmViewer.canvas.width, window.ptmViewer.canvas.height]);
  console.log(`  SPEED (headless Chromium, SwiftShader software GL, shared machine): 1024x1024 PTM, canvas ` +
              `${canvas.join("x")}: load to first frame ${loadMs.toFixed(0)} ms (page open ${wall} ms), ` +
              `frame ${frameMs.toFixed(1)} ms (${(1000 / frameMs).toFixed(1)} fps); stages (ms since navigation): ` +
              Object.entries(stages).map(([k, v]) => k + " " + v.toFixed(0)).join(", "));
  fs.writeFileSync(path.join(ARTIFACTS, "speed.json"), JSON.stringify({ loadMs, wallMs: wall, frameMs, canvas, stages }) + "\n");
  assert.deepEqual(canvas, [1024, 768]);
  assert.ok(frameMs > 0 && Number.isFinite(loadMs));
  await shot(page, "speed-sphere-1024");
  assert.deepEqual(page.errors, []);
  await page.close();
});
