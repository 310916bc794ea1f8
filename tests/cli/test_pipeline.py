#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""End-to-end tests of the ptmkit commands that make PTMs: fit, lights, synth, apply-map, demo, view,
and the whole real-data pipeline (lights on the chrome sphere -> fit of the rock -> synth -> relight).

Run by CTest (see CMakeLists.txt) with the same environment as test_cli.py, whose helpers it reuses.
Inputs are generated here: photos rendered from a known biquadratic (so a fit must reproduce them
to within 8-bit rounding) and a chrome sphere whose highlights sit where known lights mirror.
"""
import json
import math
import os
import re
import struct
import sys
import time
import unittest
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_cli import DOME, FIX, RealData, Tmp, dome, needs_data, poly, read_pfm, read_png, run  # noqa: E402

TEXTURE = os.path.join(FIX, "texture.ptm")  # 64x64 LRGB example (make_fixtures.cpp)


def write_png(path, w, h, channels, pixels):
    """8-bit PNG (gray or RGB) from a flat row-major list of 0..255 ints."""
    ctype = {1: 0, 3: 2}[channels]
    stride = w * channels
    raw = b"".join(b"\0" + bytes(pixels[y * stride:(y + 1) * stride]) for y in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, ctype, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def write_pfm(path, w, h, rows):
    """3-channel PFM, rows given top first (the file stores them bottom first)."""
    with open(path, "wb") as f:
        f.write(f"PF\n{w} {h}\n-1.0\n".encode())
        for row in reversed(rows):
            f.write(struct.pack("<" + "f" * len(row), *row))


def hemisphere_lights(n, min_elev=35.0):
    """n unit lights spread over azimuth, elevations cycling between min_elev and ~80 degrees."""
    lights = []
    for i in range(n):
        az = 2 * math.pi * i / n + 0.3
        el = math.radians(min_elev + (80 - min_elev) * ((i * 7) % n) / max(n - 1, 1))
        lights.append((math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)))
    return lights


def render_dome(u, v, w, h):
    """The dome fixture's polynomial (test_cli.dome) times its colour at light (u, v), as 8-bit RGB."""
    px = []
    for y in range(h):
        for x in range(w):
            a, colour = dome(x, y, w, h)
            lum = poly(a, u, v)
            px += [max(0, min(255, round(255 * lum * c))) for c in colour]
    return px


def write_lp(path, entries):
    with open(path, "w") as f:
        f.write(f"{len(entries)}\n")
        for name, (x, y, z) in entries:
            f.write(f"{name} {x:.6f} {y:.6f} {z:.6f}\n")


def angle_deg(a, b):
    na, nb = math.sqrt(sum(c * c for c in a)), math.sqrt(sum(c * c for c in b))
    dot = sum(p * q for p, q in zip(a, b)) / (na * nb)
    return math.degrees(math.acos(max(-1.0, min(1.0, dot))))


def read_lp(path):
    with open(path) as f:
        n = int(f.readline())
        lines = [f.readline().split() for _ in range(n)]
    return [(parts[0], tuple(float(c) for c in parts[1:4])) for parts in lines]


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def info(path):
    return json.loads(run("info", path, "--json", check=0)[1])


def parse_report(out):
    """`fit --report` table -> {photo: [file rmse, model rmse, (loo file, loo model)]}, including 'all'."""
    rows = {}
    for line in out.splitlines()[1:]:
        parts = line.split()
        if len(parts) >= 2:
            rows[parts[0]] = [float(p) for p in parts[1:]]
    return rows


class Capture(Tmp):
    """A rendered capture of the dome fixture: PW x PH photos under N lights, with their .lp."""
    PW, PH, N = 24, 16, 10

    def make_capture(self, folder="cap", n=N, w=PW, h=PH):
        d = self.path(folder)
        os.makedirs(d, exist_ok=True)
        lights = hemisphere_lights(n)
        entries = []
        for i, l in enumerate(lights):
            name = f"photo.{i}.png"
            write_png(os.path.join(d, name), w, h, 3, render_dome(l[0], l[1], w, h))
            entries.append((name, l))
        lp = os.path.join(d, "lights.lp")
        write_lp(lp, entries)
        return d, lp, lights

    def max_diff_png(self, a, b):
        wa, ha, ca, _, ra = read_png(a)
        wb, hb, cb, _, rb = read_png(b)
        self.assertEqual((wa, ha, ca), (wb, hb, cb))
        return max(abs(p - q) for r1, r2 in zip(ra, rb) for p, q in zip(r1, r2))


class Test_fit(Capture):
    def test_lrgb_and_rgb_reproduce_the_photos(self):
        _, lp, lights = self.make_capture()
        for fmt, kind in (("lrgb", "LRGB"), ("rgb", "RGB")):
            out = self.path(f"{fmt}.ptm")
            _, rep, _ = run("fit", "--lp", lp, "--format", fmt, "--report", "-o", out, "--quiet", check=0)
            rows = parse_report(rep)
            self.assertEqual(len(rows), self.N + 1, rep)  # one line per photo + "all"
            for i in range(self.N):
                # The photos are an exact biquadratic: only 8-bit rounding (and coefficient quantisation) remains.
                self.assertLess(rows[f"photo.{i}.png"][0], 1.5, f"{fmt}: {rep}")
            self.assertLess(rows["all"][0], 1.0, f"{fmt}: {rep}")
            # The file's figure is the written file's: quantisation only adds to the model's.
            self.assertEqual(len(rows["all"]), 2, rep)
            self.assertGreaterEqual(rows["all"][0] + 0.01, rows["all"][1], f"{fmt}: {rep}")
            meta = info(out)
            self.assertEqual((meta["width"], meta["height"], meta["kind"]), (self.PW, self.PH, kind))
            # Relit at a capture light, the PTM gives back that photo.
            relit = self.path(f"{fmt}.png")
            l = lights[3]
            run("relight", out, "--light", f"{l[0]},{l[1]},{l[2]}", "-o", relit, check=0)
            self.assertLessEqual(self.max_diff_png(relit, os.path.join(os.path.dirname(lp), "photo.3.png")), 3, fmt)

    def make_near_capture(self, radius=1.5, w=40, h=30, n=14):
        """A flat matte white-ish plane under lamps on a dome of `radius` image widths: each pixel
        sees its own direction and the 1/d² falloff (d0² = the lamps' mean squared distance)."""
        d = self.path("near")
        os.makedirs(d, exist_ok=True)
        lights = hemisphere_lights(n)
        d0sq = radius * radius
        entries = []
        for i, l in enumerate(lights):
            px = []
            for y in range(h):
                for x in range(w):
                    u, v = (x + 0.5 - w / 2) / w, (h / 2 - y - 0.5) / w
                    dx, dy, dz = l[0] * radius - u, l[1] * radius - v, l[2] * radius
                    d2 = dx * dx + dy * dy + dz * dz
                    shade = 0.6 * dz / math.sqrt(d2) * d0sq / d2
                    px += [min(255, round(255 * shade * c)) for c in (1.0, 0.8, 0.6)]
            name = f"photo.{i}.png"
            write_png(os.path.join(d, name), w, h, 3, px)
            entries.append((name, l))
        lp = os.path.join(d, "lights.lp")
        write_lp(lp, entries)
        return d, lp, lights

    def overhead_spread(self, ptm):
        png = self.path("overhead.png")
        run("relight", ptm, "--light", "0,0,1", "-o", png, check=0)
        _, _, _, _, rows = read_png(png)
        reds = [r[x] for r in rows for x in range(0, len(r), 3)]
        return max(reds) - min(reds)

    def test_near_lights_from_a_dome(self):
        _, lp, lights = self.make_near_capture()
        plain, near, domed = self.path("plain.ptm"), self.path("near.ptm"), self.path("domed.ptm")
        run("fit", "--lp", lp, "-o", plain, "--quiet", check=0)
        run("fit", "--lp", lp, "--dome-radius", "1.5", "-o", near, "--quiet", check=0)
        # Relit from above, the flat plane is flat again with each pixel's own light (the
        # directions from the centre leave the "spotlight").
        self.assertGreater(self.overhead_spread(plain), 8)
        self.assertLessEqual(self.overhead_spread(near), 3)
        # The same geometry as a .dome in mm (spherical: directions on the dome's sphere) gives the same file.
        dome = self.path("d.dome")
        with open(dome, "w") as f:
            json.dump({"imageWidth": 200.0, "domeDiameter": 600.0, "verticalOffset": 0, "lightConfiguration": "spherical",
                       "directions": [{"x": l[0], "y": l[1], "z": l[2]} for l in lights]}, f)
        run("fit", "--lp", lp, "--dome", dome, "-o", domed, "--quiet", check=0)
        self.assertLessEqual(self.max_diff_png(self.relit(near), self.relit(domed)), 1)
        # A directional dome changes nothing: the same bytes as the .lp alone.
        with open(dome, "w") as f:
            json.dump({"lightConfiguration": "directional"}, f)
        run("fit", "--lp", lp, "--dome", dome, "-o", domed, "--quiet", check=0)
        with open(plain, "rb") as a, open(domed, "rb") as b:
            self.assertEqual(a.read(), b.read())

    def test_hsh_with_near_lights(self):
        # 30 lamps: 14 leave the 9-term fit ill-conditioned enough to vary from pixel to pixel.
        _, lp, _ = self.make_near_capture(n=30)
        plain, near, domed = self.path("plain.rti"), self.path("near.rti"), self.path("domed.rti")
        run("fit", "--lp", lp, "-o", plain, "--quiet", check=0)
        run("fit", "--lp", lp, "--dome-radius", "1.5", "-o", near, "--quiet", check=0)
        self.assertGreater(self.overhead_spread(plain), 8)
        self.assertLessEqual(self.overhead_spread(near), 3)
        # A directional dome: the same bytes as the .lp alone.
        dome = self.path("dir.dome")
        with open(dome, "w") as f:
            json.dump({"lightConfiguration": "directional"}, f)
        run("fit", "--lp", lp, "--dome", dome, "-o", domed, "--quiet", check=0)
        with open(plain, "rb") as a, open(domed, "rb") as b:
            self.assertEqual(a.read(), b.read())

    def relit(self, ptm):
        png = ptm + ".png"
        run("relight", ptm, "--light", "0.3,0.2", "-o", png, check=0)
        return png

    def test_bad_domes_name_the_file_and_the_light(self):
        _, lp, lights = self.make_near_capture(n=8, w=16, h=12)
        out = self.path("o.ptm")
        dome = self.path("bad.dome")

        def expect(doc, *parts, code=1):
            with open(dome, "w") as f:
                f.write(doc if isinstance(doc, str) else json.dumps(doc))
            _, _, err = run("fit", "--lp", lp, "--dome", dome, "-o", out, check=code)
            for p in parts:
                self.assertIn(p, err)
            self.assertFalse(os.path.exists(out), err)

        pos = [{"x": l[0] * 300, "y": l[1] * 300, "z": l[2] * 300} for l in lights]
        expect({"imageWidth": 100, "lightConfiguration": "lights3d", "positions3d": pos[:7]}, dome, "7 lights", "8 lights in")
        expect({"lightConfiguration": "lights3d", "positions3d": pos}, dome, "image width")
        low = [dict(p) for p in pos]
        low[5]["z"] = -3
        expect({"imageWidth": 100, "lightConfiguration": "lights3d", "positions3d": low}, dome, "light 5")
        expect('{"imageWidth": 100,}', dome, "JSON syntax error at line 1")
        expect({"imageWidth": 100, "lightConfiguration": "spherical", "directions": [{"x": 0, "y": 0, "z": 1}] * 8},
               dome, "domeDiameter")
        _, _, err = run("fit", "--lp", lp, "--dome-radius", "0", "-o", out, check=2)
        self.assertIn("--dome-radius", err)
        _, _, err = run("fit", "--lp", lp, "--dome-radius", "1.5", "--report", "-o", out, check=2)
        self.assertIn("near lights", err)

    def test_hsh(self):
        d, lp, lights = self.make_capture(n=14)
        errors = {}
        for order, terms in ((2, 4), (3, 9)):
            out = self.path(f"h{order}.rti")
            _, rep, _ = run("fit", "--lp", lp, "--format", "hsh", "--order", str(order), "--report", "-o", out,
                            "--quiet", check=0)
            rows = parse_report(rep)
            self.assertEqual(len(rows), 14 + 1, rep)
            errors[order] = rows["all"][0]
            meta = info(out)
            self.assertEqual((meta["format"], meta["width"], meta["height"], meta["terms"]),
                             ("HSH RTI", self.PW, self.PH, terms))
            self.assertEqual(len(meta["scale"]), terms)
            relit = self.path(f"h{order}.png")
            l = lights[3]
            run("relight", out, "--light", f"{l[0]},{l[1]},{l[2]}", "-o", relit, check=0)
            # The dome is a biquadratic, not an HSH function: order 3 follows it to a few levels.
            self.assertLessEqual(self.max_diff_png(relit, os.path.join(d, "photo.3.png")), 12 if order == 3 else 40)
        self.assertLess(errors[3], 2.5, errors)
        self.assertLess(errors[3], errors[2], errors)
        # Order 3 is the default for an .rti output, from a folder with --lp as well.
        run("fit", d, "--lp", lp, "-o", self.path("default.rti"), "--quiet", check=0)
        self.assertEqual(info(self.path("default.rti"))["terms"], 9)
        # PTM -> HSH -> PTM.
        ptm = self.path("src.ptm")
        run("fit", "--lp", lp, "-o", ptm, "--quiet", check=0)
        run("convert", ptm, self.path("conv.rti"), "--quiet", check=0)
        self.assertEqual(info(self.path("conv.rti"))["terms"], 9)
        run("convert", self.path("conv.rti"), self.path("back.ptm"), "--quiet", check=0)
        for name in ("conv.rti", "back.ptm", "src.ptm"):
            run("relight", self.path(name), "--light", "0.2,0.1,0.97", "-o", self.path(name + ".png"), check=0)
        self.assertLessEqual(self.max_diff_png(self.path("conv.rti.png"), self.path("src.ptm.png")), 6)
        self.assertUsage("fit", "--lp", lp, "--format", "hsh", "--order", "4", "-o", self.path("x.rti"), mention="--order")
        self.assertUsage("fit", "--lp", lp, "--format", "hsh", "-o", self.path("x.ptm"), mention=".rti")
        self.assertUsage("fit", "--lp", lp, "--format", "rgb", "-o", self.path("x.rti"), mention="hsh")
        self.assertUsage("fit", "--lp", lp, "--order", "2", "-o", self.path("x.ptm"), mention="--order")
        self.assertUsage("fit", "--lp", lp, "--format", "hsh", "--leave-one-out", "-o", self.path("x.rti"))
        self.assertUsage("convert", ptm, self.path("x.rti"), "--format", "rgb", mention=".rti")
        self.assertUsage("convert", ptm, self.path("x.ptm"), "--order", "2", mention="--order")
        self.assertFalse(os.path.exists(self.path("x.rti")))

    def test_folder_with_lp_elsewhere(self):
        d, lp, _ = self.make_capture()
        # The .lp's names are not used in folder mode: photos pair with lights in natural order.
        other = self.path("other.lp")
        write_lp(other, [(f"elsewhere.{i}.png", l) for i, l in enumerate(hemisphere_lights(self.N))])
        os.remove(lp)
        out = self.path("f.ptm")
        _, rep, _ = run("fit", d, "--lp", other, "-o", out, "--report", "--quiet", check=0)
        self.assertLess(parse_report(rep)["all"][0], 1.0, rep)
        self.assertIn("photo.9.png", rep)

    def test_jpeg(self):
        _, lp, lights = self.make_capture()
        out = self.path("j.ptm")
        run("fit", "--lp", lp, "--jpeg", "90", "-o", out, "--quiet", check=0)
        meta = info(out)
        self.assertEqual((meta["format"], meta["jpeg_quality"]), ("PTM_FORMAT_JPEG_LRGB", 90))
        relit = self.path("j.png")
        l = lights[0]
        run("relight", out, "--light", f"{l[0]},{l[1]},{l[2]}", "-o", relit, check=0)
        # Lossy, but a smooth image at quality 90 stays within a few levels of the photo.
        self.assertLessEqual(self.max_diff_png(relit, os.path.join(os.path.dirname(lp), "photo.0.png")), 12)
        self.assertUsage("fit", "--lp", lp, "--jpeg", "0", "-o", out, mention="1..100")
        self.assertUsage("fit", "--lp", lp, "--jpeg", "90", "--format", "rgb", "-o", out, mention="--format lrgb")

    def test_trim_rejects_an_outlier(self):
        d, lp, lights = self.make_capture(n=12)
        # A saturated specular flash in photo 5 only: a plain fit bends towards it, --trim 1 drops it.
        w, h = self.PW, self.PH
        l5 = lights[5]
        px = render_dome(l5[0], l5[1], w, h)
        for y in range(4, 12):
            for x in range(6, 18):
                px[3 * (y * w + x):3 * (y * w + x) + 3] = [255, 255, 255]
        write_png(os.path.join(d, "photo.5.png"), w, h, 3, px)
        errors = {}
        for trim in ("0", "1"):
            out = self.path(f"t{trim}.ptm")
            _, rep, _ = run("fit", "--lp", lp, "--trim", trim, "--report", "-o", out, "--quiet", check=0)
            rows = parse_report(rep)
            errors[trim] = max(rows[f"photo.{i}.png"][0] for i in range(12) if i != 5)
        self.assertLess(errors["1"], 1.5, errors)
        self.assertGreater(errors["0"], 2 * errors["1"], errors)

    def test_leave_one_out(self):
        _, lp, _ = self.make_capture()
        _, rep, _ = run("fit", "--lp", lp, "--report", "--leave-one-out", "-o", self.path("l.ptm"), "--quiet", check=0)
        self.assertIn("leave-one-out", rep.splitlines()[0])
        rows = parse_report(rep)
        for name, vals in rows.items():
            self.assertEqual(len(vals), 4, rep)  # file, model, leave-one-out file, model
            # An exact biquadratic is predicted from the other 9 lights almost as well as fitted.
            self.assertLess(vals[2], 3.0, f"{name}: {rep}")
            self.assertGreaterEqual(vals[2] + 0.05, vals[0], f"{name}: {rep}")
            self.assertGreaterEqual(vals[3] + 0.05, vals[1], f"{name}: {rep}")

    def test_usage_errors(self):
        d, lp, _ = self.make_capture()
        out = self.path("x.ptm")
        self.assertUsage("fit", "-o", out, mention="--lp")
        self.assertUsage("fit", "--lp", lp, "--format", "yuv", "-o", out, mention="yuv")
        self.assertFalse(os.path.exists(out))

    def test_bad_captures(self):
        out = self.path("x.ptm")
        d, lp, lights = self.make_capture("few", n=5)
        code, _, err = run("fit", "--lp", lp, "-o", out)
        self.assertEqual(code, 1, err)
        self.assertRegex(err, r"at least 6 .*\b5\b")

        d, lp, lights = self.make_capture("missing")
        os.remove(os.path.join(d, "photo.4.png"))
        self.assertFails("fit", "--lp", lp, "-o", out, mention="photo.4.png")

        d, lp, lights = self.make_capture("sizes")
        write_png(os.path.join(d, "photo.7.png"), self.PW + 2, self.PH, 3, render_dome(0.1, 0.1, self.PW + 2, self.PH))
        self.assertFails("fit", "--lp", lp, "-o", out, mention="photo.7.png")

        # Folder + .lp with different counts names both.
        d, _, _ = self.make_capture("count")
        few = self.path("few/lights.lp")
        code, _, err = run("fit", d, "--lp", few, "-o", out)
        self.assertEqual(code, 1, err)
        self.assertIn("few", err)
        self.assertFalse(os.path.exists(out))


def render_sphere(w, h, cx, cy, r, light, sigma=1.2):
    """A chrome sphere (dim grey disc) with a sharp highlight where `light` mirrors towards the viewer +z."""
    px = [0] * (w * h)
    if light is not None:
        hx, hy, hz = light[0], light[1], light[2] + 1.0  # half vector of light and view = the normal
        n = math.sqrt(hx * hx + hy * hy + hz * hz)
        sx, sy = cx + r * hx / n, cy - r * hy / n  # image y points down
    for y in range(h):
        for x in range(w):
            if (x + 0.5 - cx) ** 2 + (y + 0.5 - cy) ** 2 <= r * r:
                v = 40.0
                if light is not None:
                    d2 = (x + 0.5 - sx) ** 2 + (y + 0.5 - sy) ** 2
                    v += 215.0 * math.exp(-d2 / (2 * sigma * sigma))
                px[y * w + x] = min(255, round(v))
    return px


class Test_lights(Tmp):
    W, H, CX, CY, R = 96, 80, 46.0, 41.0, 34.0
    N = 12

    def make_two_spheres(self, shuffle=False):
        """Two mirror spheres resting on the object plane in one frame under point lamps on a dome
        of radius 1.5 image widths (orthographic camera); `shuffle` lights sphere B with another lamp."""
        w, h, n = 160, 100, 8
        spheres = ((40.0, 50.0, 30.0), (120.0, 52.0, 30.0))
        d = self.path("two")
        os.makedirs(d)
        lamps = [tuple(1.5 * c for c in l) for l in hemisphere_lights(n)]
        for i in range(n):
            px = [0] * (w * h)
            for k, (cx, cy, r) in enumerate(spheres):
                lamp = lamps[(i + 3) % n if shuffle and k == 1 else i]
                rho, c = r / w, ((cx - w / 2) / w, (h / 2 - cy) / w, r / w)
                nrm = (0.0, 0.0, 1.0)
                for _ in range(40):  # the normal halving the view (+z) and the direction to the lamp
                    l = [lamp[j] - (c[j] + rho * nrm[j]) for j in range(3)]
                    ln = math.sqrt(sum(v * v for v in l))
                    m = (l[0] / ln, l[1] / ln, l[2] / ln + 1)
                    mn = math.sqrt(sum(v * v for v in m))
                    nrm = tuple(v / mn for v in m)
                hx, hy = cx + r * nrm[0], cy - r * nrm[1]
                for y in range(int(cy - r), int(cy + r) + 1):
                    for x in range(int(cx - r), int(cx + r) + 1):
                        if (x + 0.5 - cx) ** 2 + (y + 0.5 - cy) ** 2 <= r * r:
                            d2 = (x + 0.5 - hx) ** 2 + (y + 0.5 - hy) ** 2
                            px[y * w + x] = max(px[y * w + x], min(255, round(40 + 215 * math.exp(-d2 / 8.0))))
            write_png(os.path.join(d, f"ball.{i}.png"), w, h, 1, px)
        return d, spheres, lamps

    def test_positions_from_two_spheres(self):
        d, spheres, lamps = self.make_two_spheres()
        out, lp, diag = self.path("l.dome"), self.path("l.lp"), self.path("d.png")
        circles = [f"{cx},{cy},{r}" for cx, cy, r in spheres]
        _, _, err = run("lights", "--sphere", d, "--circle", circles[0], "--sphere", d, "--circle", circles[1],
                        "-o", out, "--lp", lp, "--diagnostic", diag, check=0)
        self.assertIn("miss", err)
        with open(out) as f:
            dome = json.load(f)
        self.assertEqual(dome["lightConfiguration"], "lights3d")
        self.assertEqual(dome["imageWidth"], 1)
        got = [(p["x"], p["y"], p["z"]) for p in dome["positions3d"]]
        self.assertEqual(len(got), len(lamps))
        for g, t in zip(got, lamps):
            self.assertLess(math.dist(g, t) / 1.5, 0.05, f"{g} vs {t}")
            self.assertLess(angle_deg(g, t), 2.0)
        self.assertEqual(len(read_lp(lp)), len(lamps))
        w, h, c, _, _ = read_png(diag)
        self.assertEqual((w, h, c), (160, 100, 3))
        # The .lp names the photos and the .dome gives their lamps, in the same order: they fit together.
        run("fit", "--lp", lp, "--dome", out, "-o", self.path("x.ptm"), "--quiet", check=0)
        # Rays of different lamps do not meet: an error naming the light, nothing written.
        shuffled, _, _ = self.make_two_spheres_in("shuf")
        out2 = self.path("bad.dome")
        _, _, err = run("lights", "--sphere", shuffled, "--circle", circles[0], "--sphere", shuffled, "--circle", circles[1],
                        "-o", out2, check=1)
        self.assertIn("light ", err)
        self.assertIn("nothing written", err)
        self.assertFalse(os.path.exists(out2))
        # One sphere into a .dome: its directions.
        out3 = self.path("one.dome")
        run("lights", "--sphere", d, "--circle", circles[0], "-o", out3, check=0)
        with open(out3) as f:
            self.assertEqual(json.load(f)["lightConfiguration"], "directional")

    def make_two_spheres_in(self, folder):
        real = self.path
        try:
            self.path = lambda name: real(folder if name == "two" else name)
            return self.make_two_spheres(shuffle=True)
        finally:
            self.path = real

    def make_sphere(self, dark=None):
        d = self.path("chrome")
        os.makedirs(d)
        lights = hemisphere_lights(self.N, min_elev=40.0)
        for i, l in enumerate(lights):
            write_png(os.path.join(d, f"ball.{i}.png"), self.W, self.H, 1,
                      render_sphere(self.W, self.H, self.CX, self.CY, self.R, None if i == dark else l))
        mask = [255 if (x + 0.5 - self.CX) ** 2 + (y + 0.5 - self.CY) ** 2 <= self.R ** 2 else 0
                for y in range(self.H) for x in range(self.W)]
        write_png(os.path.join(d, "ball.mask.png"), self.W, self.H, 1, mask)
        return d, lights

    def check_lp(self, lp, lights, skip=()):
        entries = read_lp(lp)
        expected = [i for i in range(self.N) if i not in skip]
        # Natural order: ball.2 before ball.10, and the mask is not a photo.
        self.assertEqual([os.path.basename(n) for n, _ in entries], [f"ball.{i}.png" for i in expected])
        for (name, got), i in zip(entries, expected):
            self.assertLess(angle_deg(got, lights[i]), 3.0, f"{name}: {got} vs {lights[i]}")
            self.assertAlmostEqual(sum(c * c for c in got), 1.0, places=3)

    def test_mask_and_diagnostic(self):
        d, lights = self.make_sphere()
        lp, diag = self.path("l.lp"), self.path("d.png")
        run("lights", "--sphere", d, "--mask", os.path.join(d, "ball.mask.png"), "-o", lp,
            "--diagnostic", diag, "--quiet", check=0)
        self.check_lp(lp, lights)
        self.assertEqual(read_png(diag)[:2], (self.W, self.H))
        # The .lp is usable as is: the names resolve relative to its folder.
        for name, _ in read_lp(lp):
            self.assertTrue(os.path.exists(os.path.join(self.dir, name)), name)

    def test_default_mask_and_circle(self):
        d, lights = self.make_sphere()
        lp = self.path("m.lp")
        run("lights", "--sphere", d, "-o", lp, "--quiet", check=0)  # the folder's *mask* image
        self.check_lp(lp, lights)
        lp2 = self.path("c.lp")
        run("lights", "--sphere", d, "--circle", f"{self.CX},{self.CY},{self.R}", "-o", lp2, "--quiet", check=0)
        self.check_lp(lp2, lights)
        self.assertUsage("lights", "--sphere", d, "--circle", "1,2", "-o", lp2, mention="--circle")

    def test_sphere_searched_without_a_mask(self):
        d, lights = self.make_sphere()
        os.remove(os.path.join(d, "ball.mask.png"))
        lp = self.path("s.lp")
        _, _, err = run("lights", "--sphere", d, "-o", lp, check=0)
        self.assertIn("sphere found", err)
        self.check_lp(lp, lights)
        run("lights", "--sphere", d, "--region", "5,0,90,80", "-o", lp, "--quiet", check=0)
        self.check_lp(lp, lights)
        self.assertUsage("lights", "--sphere", d, "--region", "0,0,40,40", "--circle", "46,41,34", "-o", lp,
                         mention="--region")
        self.assertFails("lights", "--sphere", d, "--region", "0,0,20,20", "-o", self.path("none.lp"),
                         mention="no sphere outline")
        self.assertFalse(os.path.exists(self.path("none.lp")))

    def test_photo_without_highlight(self):
        d, lights = self.make_sphere(dark=6)
        lp = self.path("l.lp")
        code, _, err = run("lights", "--sphere", d, "-o", lp, "--quiet")
        self.assertEqual(code, 1, err)
        self.assertIn("ball.6.png", err)
        self.check_lp(lp, lights, skip=(6,))  # still written: 11 lights remain

    def test_empty_folder(self):
        d = self.path("empty")
        os.makedirs(d)
        self.assertFails("lights", "--sphere", d, "--circle", "10,10,5", "-o", self.path("l.lp"), mention="empty")


def relit_pfm(test, ptm, light, name):
    out = test.path(name)
    run("relight", ptm, "--light", light, "-o", out, check=0)
    return read_pfm(out)


class Test_synth(Capture):
    SYN = ("--block", "16", "--quiet")

    def synth(self, name, *extra, size="96x96"):
        out = self.path(name)
        run("synth", TEXTURE, "--size", size, "-o", out, *self.SYN, *extra, check=0)
        return out

    def test_sizes(self):
        for size in ("96x96", "80x48", "17x33"):
            meta = info(self.synth(f"s{size}.ptm", size=size))
            self.assertEqual(f"{meta['width']}x{meta['height']}", size)
            self.assertEqual(meta["kind"], "LRGB")

    def test_seed_and_search(self):
        a = read_bytes(self.synth("a.ptm", "--seed", "3"))
        self.assertEqual(a, read_bytes(self.synth("b.ptm", "--seed", "3", "--threads", "1")))
        self.assertNotEqual(a, read_bytes(self.synth("c.ptm", "--seed", "4")))
        self.assertEqual(a, read_bytes(self.synth("d.ptm", "--seed", "3", "--search", "brute")))

    def test_hsh(self):
        # An HSH example (converted from the texture fixture) synthesizes an .rti, with the same options.
        rti = self.path("tex.rti")
        run("convert", TEXTURE, rti, "--quiet", check=0)
        def synth(name, *extra):
            out = self.path(name)
            run("synth", rti, "--size", "80x72", "-o", out, "--block", "16", "--quiet", *extra, check=0)
            return out
        a = read_bytes(synth("a.rti", "--seed", "3", "--map", self.path("a.pfm")))
        self.assertEqual(a, read_bytes(synth("b.rti", "--seed", "3", "--search", "brute", "--threads", "1")))
        self.assertNotEqual(a, read_bytes(synth("c.rti", "--seed", "4")))
        for extra in (("--tile",), ("--seam", "blend", "--overlap", "4", "--tolerance", "0")):
            fast = read_bytes(synth("f.rti", "--seed", "5", *extra))
            self.assertEqual(fast, read_bytes(synth("g.rti", "--seed", "5", "--search", "brute", *extra)), extra)
        meta = info(self.path("a.rti"))
        self.assertEqual((meta["format"], meta["width"], meta["height"], meta["terms"]), ("HSH RTI", 80, 72, 9))
        self.assertTrue(os.path.getsize(self.path("a.pfm")) > 80 * 72 * 12)
        self.assertUsage("synth", rti, "--size", "80x72", "-o", self.path("x.ptm"), mention=".rti")
        self.assertUsage("synth", rti, "--size", "80x72", "--basis", "disk", "-o", self.path("x.rti"), mention="--basis")
        self.assertUsage("synth", TEXTURE, "--size", "80x72", "-o", self.path("x.rti"), mention=".rti")

    def test_tile_and_blend(self):
        cut = read_bytes(self.synth("cut.ptm", "--seed", "1"))
        tiled = self.synth("tile.ptm", "--seed", "1", "--tile")
        self.assertEqual((info(tiled)["width"], info(tiled)["height"]), (96, 96))
        self.assertNotEqual(cut, read_bytes(tiled))
        blend = self.synth("blend.ptm", "--seed", "1", "--seam", "blend")
        self.assertNotEqual(cut, read_bytes(blend))
        self.assertUsage("synth", TEXTURE, "--size", "96x96", "--seam", "glue", "-o", self.path("x.ptm"), mention="glue")

    def test_map_and_apply_map(self):
        out = self.synth("m.ptm", "--seed", "2", "--map", self.path("map.pfm"))
        mw, mh, _, rows = read_pfm(self.path("map.pfm"))
        self.assertEqual((mw, mh), (96, 96))
        for row in rows:
            for x in range(mw):
                sx, sy = row[3 * x], row[3 * x + 1]
                self.assertTrue(0 <= sx < 64 and 0 <= sy < 64 and sx == int(sx) and sy == int(sy), (sx, sy))
        # The map applied to the example PTM reproduces the synthesis (cut seams: every weight is 1).
        again = self.path("again.ptm")
        run("apply-map", self.path("map.pfm"), TEXTURE, "-o", again, check=0)
        self.assertEqual(read_bytes(again), read_bytes(out))
        # ... and applied to an image of the example (here: the example relit), gives the synthesis relit.
        ex = self.path("ex.png")
        run("relight", TEXTURE, "--light", "0.3,-0.4", "-o", ex, check=0)
        moved, syn = self.path("moved.png"), self.path("syn.png")
        run("apply-map", self.path("map.pfm"), ex, "-o", moved, check=0)
        run("relight", out, "--light", "0.3,-0.4", "-o", syn, check=0)
        # Equal up to the rounding of the synthesized file's own coefficient scale/bias.
        self.assertLessEqual(self.max_diff_png(moved, syn), 2)

    def test_apply_map_errors(self):
        self.synth("m.ptm", "--map", self.path("map.pfm"))
        self.assertFails("apply-map", self.path("map.pfm"), DOME, "-o", self.path("x.ptm"), mention="map.pfm")
        self.assertFails("apply-map", TEXTURE, TEXTURE, "-o", self.path("x.ptm"), mention="texture.ptm")
        self.assertUsage("apply-map", self.path("map.pfm"), "-o", self.path("x.ptm"))
        self.assertFalse(os.path.exists(self.path("x.ptm")))

    def test_parameter_errors(self):
        out = self.path("x.ptm")

        def fails(*extra, mention):
            code, _, err = run("synth", TEXTURE, "-o", out, *extra)
            self.assertIn(code, (1, 2), err)
            self.assertIn(mention, err)

        fails("--size", "96x96", "--block", "80", mention="64x64")
        fails("--size", "96x96", "--block", "16", "--overlap", "16", mention="overlap")
        self.assertUsage("synth", TEXTURE, "-o", out, "--size", "96", mention="--size")
        self.assertUsage("synth", TEXTURE, "-o", out, "--size", "0x10", mention="--size")
        self.assertUsage("synth", TEXTURE, "-o", out, mention="--size")
        self.assertFails("synth", self.path("none.ptm"), "--size", "96x96", "-o", out, mention="none.ptm")
        self.assertFalse(os.path.exists(out))


class Test_demo(Tmp):
    def test_small_demo(self):
        out = self.path("demo")
        t0 = time.perf_counter()
        run("demo", "--out", out, "--example-size", "64", "--size", "128x128", "--lights", "12", "--quiet", check=0)
        print(f"\nptmkit demo (64 -> 128x128, 12 lights): {time.perf_counter() - t0:.2f} s", file=sys.stderr)
        with open(os.path.join(out, "index.html")) as f:
            page = f.read()
        linked = set(re.findall(r'(?:src|href)="([^"#?:]+)"', page))
        self.assertTrue(any(n.endswith(".png") for n in linked), page[:500])
        for name in linked:
            self.assertTrue(os.path.exists(os.path.join(out, name)), name)
        for name in linked:
            if name.endswith(".png"):
                self.assertGreater(read_png(os.path.join(out, name))[0], 0)
        ptms = [n for n in os.listdir(out) if n.endswith(".ptm")]
        self.assertTrue(ptms)
        sizes = {n: info(os.path.join(out, n)) for n in ptms}
        self.assertIn((128, 128), {(m["width"], m["height"]) for m in sizes.values()})
        self.assertIn((64, 64), {(m["width"], m["height"]) for m in sizes.values()})

    def test_bad_options(self):
        self.assertUsage("demo", "--out", self.path("d"), "--size", "big")
        code, _, err = run("demo", "--out", self.path("d"), "--lights", "3", "--example-size", "64", "--size", "64x64")
        self.assertIn(code, (1, 2), err)
        self.assertIn("lights", err)


class Test_view(Tmp):
    def test_writes_page_and_textures(self):
        out = self.path("v")
        run("view", DOME, "--out", out, "--quiet", check=0)
        files = os.listdir(out)
        self.assertIn("index.html", files)
        pngs = [n for n in files if n.endswith(".png")]
        self.assertTrue(pngs, files)
        for n in pngs:
            self.assertEqual(read_png(os.path.join(out, n))[:2], (20, 16), n)

    def test_bad_input(self):
        bad = self.path("bad.ptm")
        with open(bad, "wb") as f:
            f.write(b"PTM_1.2\nPTM_FORMAT_LRGB\n20 16\n")
        self.assertFails("view", bad, "--out", self.path("v"), mention="bad.ptm")
        self.assertFails("view", self.path("none.ptm"), "--out", self.path("v2"), mention="none.ptm")


@needs_data
class Test_pipeline_realdata(RealData):

    def test_lights_fit_synth_relight(self):
        chrome, rock = self.data("captures/chrome"), self.data("captures/rock")
        lp = self.path("chrome.lp")
        run("lights", "--sphere", chrome, "--mask", os.path.join(chrome, "chrome.mask.png"), "-o", lp,
            "--diagnostic", self.path("diag.png"), "--quiet", check=0)
        lights = read_lp(lp)
        self.assertEqual([os.path.basename(n) for n, _ in lights], [f"chrome.{i}.png" for i in range(12)])
        for name, l in lights:  # README: elevations roughly 47..82 degrees
            self.assertTrue(40 < math.degrees(math.asin(l[2])) < 88, f"{name}: {l}")

        fitted = self.path("rock.ptm")
        _, rep, _ = run("fit", rock, "--lp", lp, "--report", "-o", fitted, "--quiet", check=0)
        rows = parse_report(rep)
        self.assertEqual(len(rows), 13, rep)
        self.assertLess(rows["all"][0], 3.0, rep)  # ~2 levels measured
        self.assertLess(max(v[0] for v in rows.values()), 6.0, rep)
        meta = info(fitted)
        self.assertEqual((meta["width"], meta["height"]), (512, 340))

        # Relit at light 0, the PTM looks like photo 0 (mean error over the whole image, background included).
        l = lights[0][1]
        relit = self.path("relit.png")
        run("relight", fitted, "--light", f"{l[0]},{l[1]},{l[2]}", "-o", relit, check=0)
        _, _, _, _, a = read_png(relit)
        _, _, _, _, b = read_png(os.path.join(rock, "rock.0.png"))
        diffs = [abs(p - q) for r1, r2 in zip(a, b) for p, q in zip(r1, r2)]
        self.assertLess(sum(diffs) / len(diffs), 3.0)

        # A 96x96 crop of the rock through apply-map (a map is just source coordinates), then synth of it.
        ox, oy = 200, 120
        write_pfm(self.path("crop.pfm"), 96, 96, [[c for x in range(96) for c in (ox + x, oy + y, 1.0)] for y in range(96)])
        crop = self.path("crop.ptm")
        run("apply-map", self.path("crop.pfm"), fitted, "-o", crop, "--quiet", check=0)
        self.assertEqual((info(crop)["width"], info(crop)["height"]), (96, 96))
        syn = self.path("syn.ptm")
        run("synth", crop, "--size", "160x128", "--block", "24", "--tile", "--seed", "5", "-o", syn, "--quiet", check=0)
        self.assertEqual((info(syn)["width"], info(syn)["height"]), (160, 128))
        out = self.path("syn.png")
        run("relight", syn, "--light", f"{l[0]},{l[1]},{l[2]}", "-o", out, check=0)
        w, h, _, _, rows_px = read_png(out)
        self.assertEqual((w, h), (160, 128))
        # The synthesis is made of the crop's blocks: its relit brightness is the crop's, within the
        # spread of the crop's own 24x24 block means (quilting draws more from the crop's interior, which is
        # brighter here than its border: 8-18 levels above by seed; docs/synthesis.md).
        _, _, _, _, crop_px = read_png(relit)
        crop = [row[3 * ox:3 * (ox + 96)] for row in crop_px[oy:oy + 96]]
        mean = lambda vals: sum(vals) / len(vals)
        crop_mean = mean([v for row in crop for v in row])
        block_means = [mean([v for row in crop[y:y + 24] for v in row[3 * x:3 * (x + 24)]])
                       for y in range(0, 73, 8) for x in range(0, 73, 8)]
        block_spread = math.sqrt(mean([(m - mean(block_means)) ** 2 for m in block_means]))
        syn_vals = [v for row in rows_px for v in row]
        self.assertLess(abs(mean(syn_vals) - crop_mean), block_spread)


if __name__ == "__main__":
    unittest.main()
