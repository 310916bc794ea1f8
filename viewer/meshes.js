// SPDX-License-Identifier: Apache-2.0
// The objects a PTM can be mapped on: plane, sphere, cylinder, torus. Each is a parametric
// surface sampled on a grid; every vertex carries its position, normal, the surface directions
// of the image's x axis (tangent) and up axis (bitangent), and texture coordinates (s, t) with
// t = 0 on the image's top row. `repeat` multiplies the texture coordinates, so a tileable PTM
// tiles; the s range of closed objects is a whole number of images, so the texture wraps
// without a seam of its own, and is shifted by half an image so that the image's centre, not
// its edge, faces the camera.
(function (root) {
  "use strict";

  // f(u, v) for u, v in [0, 1] returns {p, n, tu, tv}: position, normal, dP/du and dP/dv
  // directions (v grows toward the image's top). sRange/tRange: images across u and v.
  function grid(segU, segV, sRange, tRange, repeat, f, sOffset = 0) {
    const count = (segU + 1) * (segV + 1);
    const position = new Float32Array(count * 3), normal = new Float32Array(count * 3);
    const tangent = new Float32Array(count * 3), bitangent = new Float32Array(count * 3);
    const texcoord = new Float32Array(count * 2);
    let k = 0;
    for (let j = 0; j <= segV; ++j) {
      for (let i = 0; i <= segU; ++i, ++k) {
        const u = i / segU, v = j / segV, s = f(u, v);
        position.set(s.p, 3 * k);
        normal.set(s.n, 3 * k);
        tangent.set(s.tu, 3 * k);
        bitangent.set(s.tv, 3 * k);
        texcoord[2 * k] = (u * sRange + sOffset) * repeat;
        texcoord[2 * k + 1] = (1 - v) * tRange * repeat;
      }
    }
    const index = new Uint32Array(segU * segV * 6);
    let q = 0;
    for (let j = 0; j < segV; ++j) {
      for (let i = 0; i < segU; ++i) {
        const a = j * (segU + 1) + i, b = a + 1, c = a + segU + 1, d = c + 1;
        index.set([a, b, d, a, d, c], q);  // counter-clockwise seen from outside
        q += 6;
      }
    }
    return { position, normal, tangent, bitangent, texcoord, index };
  }

  const { sin, cos, PI } = Math;

  /** The mesh of `name` for a PTM of aspect ratio width/height. */
  function makeMesh(name, aspect, repeat) {
    switch (name) {
      case "plane": {
        const hx = aspect >= 1 ? 1 : aspect, hy = aspect >= 1 ? 1 / aspect : 1;
        return grid(1, 1, 1, 1, repeat, (u, v) => ({
          p: [hx * (2 * u - 1), hy * (2 * v - 1), 0], n: [0, 0, 1], tu: [1, 0, 0], tv: [0, 1, 0],
        }));
      }
      case "sphere":
        // Longitude 0 faces the camera (+z); v runs from the south pole to the north pole.
        return grid(128, 64, 2, 1, repeat, (u, v) => {
          const phi = 2 * PI * (u - 0.5), theta = PI * (v - 0.5);
          const p = [cos(theta) * sin(phi), sin(theta), cos(theta) * cos(phi)];
          return { p, n: p, tu: [cos(phi), 0, -sin(phi)], tv: [-sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi)] };
        }, 0.5);
      case "cylinder": {
        const r = 0.8;
        return grid(128, 1, 2, 1, repeat, (u, v) => {
          const phi = 2 * PI * (u - 0.5);
          return {
            p: [r * sin(phi), 2 * v - 1, r * cos(phi)], n: [sin(phi), 0, cos(phi)], tu: [cos(phi), 0, -sin(phi)],
            tv: [0, 1, 0],
          };
        }, 0.5);
      }
      case "torus": {
        const R = 0.7, r = 0.3;
        return grid(128, 48, 2, 1, repeat, (u, v) => {
          const phi = 2 * PI * (u - 0.5), psi = 2 * PI * (v - 0.5);
          const n = [cos(psi) * sin(phi), sin(psi), cos(psi) * cos(phi)];
          const ring = R + r * cos(psi);
          return {
            p: [ring * sin(phi), r * sin(psi), ring * cos(phi)], n, tu: [cos(phi), 0, -sin(phi)],
            tv: [-sin(psi) * sin(phi), cos(psi), -sin(psi) * cos(phi)],
          };
        }, 0.5);
      }
      default:
        throw new Error("unknown object '" + name + "' (plane, sphere, cylinder or torus)");
    }
  }

  const api = { makeMesh, objects: ["plane", "sphere", "cylinder", "torus"] };
  if (typeof module !== "undefined" && module.exports) module.exports = api;
  else root.PtmMeshes = api;
})(typeof self !== "undefined" ? self : this);
