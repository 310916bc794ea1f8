// SPDX-License-Identifier: Apache-2.0
// A small PNG decoder (non-interlaced greyscale / RGB / RGBA, 8 or 16 bits per sample).
// The viewer decodes its coefficient textures itself instead of through <img>, because browsers
// may colour-manage, gamma-correct or premultiply decoded images and round 16-bit samples to
// 8 bits; here the samples arrive exactly as written. Inflate is the platform's
// DecompressionStream (browsers and Node >= 18), so this works offline with no library.
// A classic script (works from file:// pages) that is also a CommonJS module for the tests.
(function (root) {
  "use strict";

  const SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];
  const CHANNELS = { 0: 1, 2: 3, 4: 2, 6: 4 };  // PNG colour type -> samples per pixel

  async function inflate(parts) {
    const stream = new Blob(parts).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }

  function paeth(a, b, c) {
    const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
  }

  // Undoes the per-row filters; returns the raw sample bytes without the filter bytes.
  // One loop per filter type: this runs over every byte of every texture.
  function unfilter(data, width, height, bpp, name) {
    const stride = width * bpp;
    if (data.length < (stride + 1) * height) throw new Error(name + ": image data is truncated");
    const out = new Uint8Array(stride * height);
    for (let y = 0; y < height; ++y) {
      const filter = data[y * (stride + 1)];
      const src = y * (stride + 1) + 1, dst = y * stride, up = dst - stride;
      const row = data.subarray(src, src + stride);
      if (filter === 0 || (filter === 2 && y === 0)) {
        out.set(row, dst);
      } else if (filter === 1) {
        for (let i = 0; i < stride; ++i) out[dst + i] = row[i] + (i >= bpp ? out[dst + i - bpp] : 0);
      } else if (filter === 2) {
        for (let i = 0; i < stride; ++i) out[dst + i] = row[i] + out[up + i];
      } else if (filter === 3) {
        for (let i = 0; i < stride; ++i)
          out[dst + i] = row[i] + (((i >= bpp ? out[dst + i - bpp] : 0) + (y > 0 ? out[up + i] : 0)) >> 1);
      } else if (filter === 4) {
        for (let i = 0; i < stride; ++i) {
          const a = i >= bpp ? out[dst + i - bpp] : 0, b = y > 0 ? out[up + i] : 0;
          const c = y > 0 && i >= bpp ? out[up + i - bpp] : 0;
          out[dst + i] = row[i] + paeth(a, b, c);
        }
      } else {
        throw new Error(name + ": bad PNG filter type " + filter + " in row " + y);
      }
    }
    return out;  // Uint8Array stores wrap modulo 256, as the filters require
  }

  /**
   * Decodes PNG bytes. Returns {width, height, channels, bitDepth, data} where data is a
   * Uint8Array (8-bit) or Uint16Array (16-bit) of width*height*channels samples, top row first.
   * Throws an Error naming `name` for anything it does not support.
   */
  async function decodePng(buffer, name = "png") {
    const bytes = buffer instanceof Uint8Array ? buffer : new Uint8Array(buffer);
    if (bytes.length < 8 || SIGNATURE.some((v, i) => bytes[i] !== v)) throw new Error(name + ": not a PNG file");
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    let pos = 8, header = null;
    const idat = [];
    while (pos + 8 <= bytes.length) {
      const length = view.getUint32(pos);
      const type = String.fromCharCode(...bytes.subarray(pos + 4, pos + 8));
      const body = pos + 8;
      if (body + length + 4 > bytes.length) throw new Error(name + ": chunk " + type + " runs past the end");
      if (type === "IHDR") {
        header = {
          width: view.getUint32(body), height: view.getUint32(body + 4), bitDepth: bytes[body + 8],
          colourType: bytes[body + 9], interlace: bytes[body + 12],
        };
      } else if (type === "IDAT") {
        idat.push(bytes.subarray(body, body + length));
      } else if (type === "IEND") {
        break;
      }
      pos = body + length + 4;  // skip the CRC: the inflater checks the data's own Adler-32
    }
    if (!header) throw new Error(name + ": no IHDR chunk");
    const { width, height, bitDepth, colourType, interlace } = header;
    const channels = CHANNELS[colourType];
    if (!channels || (bitDepth !== 8 && bitDepth !== 16))
      throw new Error(name + ": unsupported PNG (colour type " + colourType + ", " + bitDepth + " bits)");
    if (interlace !== 0) throw new Error(name + ": interlaced PNGs are not supported");
    if (!(width > 0 && height > 0)) throw new Error(name + ": empty image");
    const bpp = channels * (bitDepth / 8);
    let inflated;
    try {
      inflated = await inflate(idat);
    } catch (e) {
      throw new Error(name + ": corrupt image data (" + e.message + ")");
    }
    const raw = unfilter(inflated, width, height, bpp, name);
    let data = raw;
    if (bitDepth === 16) {
      data = new Uint16Array(raw.length / 2);
      for (let i = 0; i < data.length; ++i) data[i] = (raw[2 * i] << 8) | raw[2 * i + 1];  // big-endian
    }
    return { width, height, channels, bitDepth, data };
  }

  const api = { decodePng };
  if (typeof module !== "undefined" && module.exports) module.exports = api;
  else root.PtmPng = api;
})(typeof self !== "undefined" ? self : this);
