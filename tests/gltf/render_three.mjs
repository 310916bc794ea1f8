// SPDX-License-Identifier: Apache-2.0
// One real client: three.js's GLTFLoader loads each material in headless Chromium and renders the
// plane from above (orthographic, one texture repeat filling the view). Each screenshot is checked
// against the maps the files were made from:
//  - ambient light only: the image follows base colour x occlusion (correlation >= 0.95);
//  - a low light from +x minus one from -x: the difference follows base colour x the normal map's
//    x component (correlation >= 0.8), so the normal texture is applied, with +x to the right.
// Screenshots are saved beside the materials (*_ambient.png, *_left.png, *_right.png).
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(path.join(process.env.NODE_PATH, "x.js"));
const { chromium } = require("playwright-core");
const THREE_DIR = path.join(process.env.NODE_PATH, "three");
const MATERIALS = process.env.MATERIALS;

const page_html = `<!doctype html><html><body style="margin:0">
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
async function pixels(url, w, h) {
  const img = new Image(); img.src = url; await img.decode();
  const c = document.createElement("canvas"); c.width = w; c.height = h;
  const g = c.getContext("2d"); g.drawImage(img, 0, 0, w, h);
  return g.getImageData(0, 0, w, h).data;
}
const lin = (v) => { v /= 255; return v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4); };
function corr(a, b) {
  let ma = 0, mb = 0; for (let i = 0; i < a.length; ++i) ma += a[i], mb += b[i]; ma /= a.length; mb /= b.length;
  let ab = 0, aa = 0, bb = 0;
  for (let i = 0; i < a.length; ++i) { const x = a[i] - ma, y = b[i] - mb; ab += x * y; aa += x * x; bb += y * y; }
  return ab / Math.sqrt(aa * bb);
}
window.check = async (file, maps, tiled, W, H) => {
  const gltf = await new GLTFLoader().loadAsync(file);
  const renderer = new THREE.WebGLRenderer({ preserveDrawingBuffer: true, antialias: false });
  renderer.setSize(W, H, false); renderer.setPixelRatio(1);
  renderer.setClearColor(0xff00ff);  // magenta: no material pixel of ours is exactly that
  document.body.appendChild(renderer.domElement);
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const x1 = tiled ? 0 : box.max.x, z1 = tiled ? 0 : box.max.z;  // tiled: the first of 2 x 2 repeats
  const camera = new THREE.OrthographicCamera(box.min.x, x1, -box.min.z, -z1, 0.1, 100);
  camera.position.set(0, 10, 0); camera.up.set(0, 0, -1); camera.lookAt(0, 0, 0);
  // The ortho frustum is in camera space: x right = +x world, y up = -z world.
  camera.left = box.min.x; camera.right = x1; camera.top = -box.min.z; camera.bottom = -z1;
  camera.position.set(0, 10, 0); camera.updateProjectionMatrix();
  const shots = {};
  const render = (lights) => {
    const scene = new THREE.Scene(); scene.add(gltf.scene);
    for (const l of lights) scene.add(l);
    renderer.render(scene, camera);
    const gl = renderer.getContext(), buf = new Uint8Array(W * H * 4);
    gl.readPixels(0, 0, W, H, gl.RGBA, gl.UNSIGNED_BYTE, buf);
    const out = new Float64Array(W * H);  // linear luminance, rows top first
    let background = 0;
    for (let y = 0; y < H; ++y) for (let x = 0; x < W; ++x) {
      const i = ((H - 1 - y) * W + x) * 4;
      if (buf[i] === 255 && buf[i + 1] === 0 && buf[i + 2] === 255) ++background;
      out[y * W + x] = 0.2126 * lin(buf[i]) + 0.7152 * lin(buf[i + 1]) + 0.0722 * lin(buf[i + 2]);
    }
    return { out, covered: 1 - background / (W * H), url: renderer.domElement.toDataURL("image/png") };
  };
  const sun = (x) => { const d = new THREE.DirectionalLight(0xffffff, 2); d.position.set(x, 0.6, 0); return d; };
  const ambient = render([new THREE.AmbientLight(0xffffff, 1)]);
  const right = render([sun(1)]), left = render([sun(-1)]);
  const base = await pixels(maps.base, W, H), normal = await pixels(maps.normal, W, H), orm = await pixels(maps.orm, W, H);
  const wantAmbient = new Float64Array(W * H), wantDiff = new Float64Array(W * H), diff = new Float64Array(W * H);
  for (let i = 0; i < W * H; ++i) {
    const b = 0.2126 * lin(base[4 * i]) + 0.7152 * lin(base[4 * i + 1]) + 0.0722 * lin(base[4 * i + 2]);
    wantAmbient[i] = b * orm[4 * i] / 255;
    wantDiff[i] = b * (normal[4 * i] / 255 * 2 - 1);
    diff[i] = right.out[i] - left.out[i];
  }
  return { ambient: corr(ambient.out, wantAmbient), normals: corr(diff, wantDiff), covered: Math.min(ambient.covered, right.covered, left.covered),
           shots: { ambient: ambient.url, right: right.url, left: left.url } };
};
window.ready = true;
</script></body></html>`;

const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url.split("?")[0]);
  let file = null;
  if (url === "/favicon.ico") { res.writeHead(204); res.end(); return; }
  if (url === "/") { res.writeHead(200, { "content-type": "text/html" }); res.end(page_html); return; }
  if (url.startsWith("/three/")) file = path.join(THREE_DIR, url.slice(7));
  if (url.startsWith("/m/")) file = path.join(MATERIALS, url.slice(3));
  if (!file || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
  const type = file.endsWith(".js") ? "text/javascript" : file.endsWith(".png") ? "image/png" : "application/octet-stream";
  res.writeHead(200, { "content-type": type }); fs.createReadStream(file).pipe(res);
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const origin = `http://127.0.0.1:${server.address().port}`;
const browser = await chromium.launch({
  executablePath: process.env.PTMKIT_CHROMIUM, headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--disable-background-networking", "--disable-component-update", "--no-first-run"],
});
let failed = false;
try {
  const page = await browser.newPage();
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(origin + "/");
  await page.waitForFunction(() => window.ready === true);
  for (const file of process.argv.slice(2)) {
    const name = path.basename(file), stem = name.replace(/\.(gltf|glb)$/, "");
    const maps = { base: `/m/${stem}_basecolor.png`, normal: `/m/${stem}_normal.png`, orm: `/m/${stem}_orm.png` };
    // (a .glb holds its textures; the run script wrote the same maps as a .gltf of the same stem)
    const tiled = stem.startsWith("tile");
    const r = await page.evaluate(([f, m, t]) => window.check(f, m, t, 200, 200), [`/m/${name}`, maps, tiled]);
    for (const [k, url] of Object.entries(r.shots))
      fs.writeFileSync(path.join(MATERIALS, `${stem}_${k}.png`), Buffer.from(url.split(",")[1], "base64"));
    console.log(`${name}: covered ${r.covered.toFixed(3)}, ambient vs base x occlusion r = ${r.ambient.toFixed(4)}, ` +
                `(+x) - (-x) light vs base x normal.x r = ${r.normals.toFixed(4)}`);
    if (!(r.covered > 0.99 && r.ambient >= 0.95 && r.normals >= 0.8)) failed = true;
  }
  if (errors.length) { console.log("console errors:\n  " + errors.join("\n  ")); failed = true; }
} finally {
  await browser.close();
  server.close();
}
process.exit(failed ? 1 : 0);
