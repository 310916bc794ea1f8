#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""End-to-end tests of the ptmkit command-line tool (run by CTest, see CMakeLists.txt).

Environment: PTMKIT_BIN (the binary), PTMKIT_FIXTURES (folder written by make_fixtures),
PTMKIT_TEST_DATA (the shared real data; tests that need it skip when it is absent, and fail instead
when PTMKIT_REQUIRE_DATA=1).
Expected values are computed here from the fixtures' known polynomials, not copied from runs.
"""
import json
import math
import os
import re
import struct
import subprocess
import sys
import tempfile
import time
import unittest
import zlib

BIN = os.environ.get("PTMKIT_BIN", "ptmkit")
FIX = os.environ.get("PTMKIT_FIXTURES", ".")
DATA = os.environ.get("PTMKIT_TEST_DATA") or os.environ.get("PTMKIT_TEST_DATA_FALLBACK", "")
# CI sets it: a data test that cannot find its data fails instead of skipping.
REQUIRE_DATA = os.environ.get("PTMKIT_REQUIRE_DATA") == "1"

DOME = os.path.join(FIX, "dome.ptm")
DOME_RGB = os.path.join(FIX, "dome_rgb.ptm")
ODD = os.path.join(FIX, "odd.ptm")
W, H = 20, 16


def run(*args, check=None):
    """Runs ptmkit; returns (exit code, stdout, stderr). check = expected exit code."""
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=60)
    if check is not None and p.returncode != check:
        raise AssertionError(f"ptmkit {' '.join(args)}: exit {p.returncode}, expected {check}\n"
                             f"stdout: {p.stdout}\nstderr: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def read_png(path):
    """Minimal PNG decoder (non-interlaced, 8/16-bit gray/GA/RGB/RGBA): (w, h, channels, bits, rows)."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, bits, ctype, _, _, interlace = ihdr
    assert interlace == 0
    channels = {0: 1, 4: 2, 2: 3, 6: 4}[ctype]
    bpp = channels * bits // 8
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        ftype, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if ftype == 1: line[i] = (line[i] + a) & 255
            elif ftype == 2: line[i] = (line[i] + b) & 255
            elif ftype == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif ftype == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        prev = line
        if bits == 16:
            rows.append([line[2 * i] << 8 | line[2 * i + 1] for i in range(w * channels)])
        else:
            rows.append(list(line))
    return w, h, channels, bits, rows


def read_pfm(path):
    """PFM reader: (w, h, channels, rows top-first of floats)."""
    with open(path, "rb") as f:
        magic = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        channels = 3 if magic == b"PF" else 1
        fmt = ("<" if scale < 0 else ">") + "f" * (w * channels)
        rows = [list(struct.unpack(fmt, f.read(4 * w * channels))) for _ in range(h)]
    return w, h, channels, rows[::-1]


def dome(x, y, w=W, h=H):
    """The fixture's coefficients a0..a5 and colour at pixel (x, y) (see make_fixtures.cpp)."""
    a3 = 0.6 * (x / (w - 1) - 0.5)
    a4 = 0.6 * (0.5 - y / (h - 1))
    colour = (0.2 + 0.6 * x / (w - 1), 0.5, 0.9 - 0.6 * y / (h - 1))
    return (-0.5, -0.5, 0.0, a3, a4, 0.8), colour


def poly(a, u, v):
    return a[0] * u * u + a[1] * v * v + a[2] * u * v + a[3] * u + a[4] * v + a[5]

def dome_lights():
    """The dome lambertianNormal fits over: 100 golden-spiral lights at 20..80 degrees, mirrored in x and y."""
    out = []
    for k in range(100):
        e, az = math.radians(20 + 60 * (k + 0.5) / 100), k * 2.399963229728653
        for sx in (1, -1):
            for sy in (1, -1):
                out.append((sx * math.cos(e) * math.cos(az), sy * math.cos(e) * math.sin(az), math.sin(e)))
    return out


def surface_normal(a):
    """The core's normal, computed independently: the least-squares Lambertian vector of the polynomial
    over the dome's lights that face the normal, iterated from the polynomial's peak (a concave dome here)."""
    det = 4 * a[0] * a[1] - a[2] ** 2
    u, v = (a[2] * a[4] - 2 * a[1] * a[3]) / det, (a[2] * a[3] - 2 * a[0] * a[4]) / det
    n = (u, v, math.sqrt(max(0.0, 1 - u * u - v * v)))
    for _ in range(5):
        m = [[0.0] * 3 for _ in range(3)]
        b = [0.0] * 3
        for l in dome_lights():
            if n[0] * l[0] + n[1] * l[1] + n[2] * l[2] < 0:
                continue
            value = poly(a, l[0], l[1])
            for i in range(3):
                b[i] += l[i] * value
                for j in range(3):
                    m[i][j] += l[i] * l[j]
        d = lambda q: (q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0])
                       + q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]))
        g = [d([[b[r] if c == k else m[r][c] for c in range(3)] for r in range(3)]) / d(m) for k in range(3)]
        length = math.sqrt(sum(x * x for x in g))
        n = tuple(x / length for x in g)
    return n



class Tmp(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="ptmkit-cli-")
        self.dir = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)

    def assertUsage(self, *args, mention=None):
        code, _, err = run(*args)
        self.assertEqual(code, 2, f"{args}: {err}")
        self.assertTrue(err.strip(), f"{args}: no message")
        if mention:
            self.assertIn(mention, err)

    def assertFails(self, *args, mention):
        code, _, err = run(*args)
        self.assertEqual(code, 1, f"{args}: {err}")
        self.assertIn(mention, err)


class Test_usage(Tmp):
    def test_overview_and_help(self):
        code, out, _ = run()
        self.assertEqual(code, 2)
        for name in ("info", "relight", "normals", "albedo", "convert"):
            self.assertIn(name, out)
        for name in ("info", "relight", "normals", "albedo", "convert"):
            _, out, _ = run("help", name, check=0)
            self.assertIn("usage: ptmkit " + name, out)
            self.assertIn("--threads", out)
            self.assertIn("--quiet", out)
            _, out2, _ = run(name, "--help", check=0)
            self.assertEqual(out, out2)

    def test_unknown_command_and_option(self):
        self.assertUsage("frobnicate", mention="unknown command")
        self.assertUsage("help", "frobnicate", mention="unknown command")
        self.assertUsage("info", DOME, "--bogus", mention="--bogus")
        self.assertUsage("info", DOME, "-x", mention="-x")

    def test_positionals_and_values(self):
        self.assertUsage("info", mention="one FILE")
        self.assertUsage("info", DOME, DOME, mention="one FILE")
        self.assertUsage("convert", DOME, mention="IN and OUT")
        self.assertUsage("relight", DOME, "-o", mention="needs a value")
        self.assertUsage("relight", DOME, "--light", "0,0,1", mention="--out")
        self.assertUsage("relight", DOME, "--light", "a,b", "-o", self.path("x.png"), mention="not a number")
        self.assertUsage("relight", DOME, "--light", "1,2,3,4", "-o", self.path("x.png"), mention="x,y")
        self.assertUsage("relight", DOME, "--light", "0,0,0", "-o", self.path("x.png"), mention="zero")
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--threads", "-1", "-o", self.path("x.png"))
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--threads", "1.5", "-o", self.path("x.png"))
        self.assertUsage("info", DOME, "--json=yes", mention="takes no value")

    def test_unknown_extensions(self):
        self.assertUsage("info", self.path("x.jpg"), mention="unsupported input")
        self.assertUsage("relight", DOME, "--light", "0,0,1", "-o", self.path("x.gif"), mention="-o writes .png, .ppm, .pgm, .pfm, .exr, .tif or .tiff, not .gif")

    def test_missing_file(self):
        missing = self.path("missing.ptm")
        for args in (("info", missing), ("info", missing, "--header-only"),
                     ("relight", missing, "--light", "0,0,1", "-o", self.path("x.png")),
                     ("normals", missing, "-o", self.path("n.png")), ("albedo", missing, "-o", self.path("a.png")),
                     ("convert", missing, self.path("out.ptm"))):
            self.assertFails(*args, mention=missing)

    def test_missing_output_folder(self):
        self.assertFails("relight", DOME, "--light", "0,0,1", "-o", self.path("no/such/x.png"), mention="no/such")


class Test_info(Tmp):
    def test_text(self):
        _, out, _ = run("info", DOME, check=0)
        self.assertIn("PTM_FORMAT_LRGB", out)
        self.assertIn("width: 20", out)
        self.assertIn("height: 16", out)
        self.assertIn("kind: LRGB", out)
        self.assertIn("scale:", out)

    def test_json_parses_and_matches_fixture(self):
        _, out, _ = run("info", DOME, "--json", check=0)
        # python3 -m json.tool is the judge of validity: a strict parser independent of ours.
        subprocess.run([sys.executable, "-m", "json.tool"], input=out, text=True, check=True, capture_output=True)
        info = json.loads(out)
        self.assertEqual((info["width"], info["height"], info["kind"]), (W, H, "LRGB"))
        self.assertEqual(info["format"], "PTM_FORMAT_LRGB")
        self.assertEqual(info["version"], "PTM_1.2")
        self.assertTrue(info["decoded"])
        self.assertEqual(len(info["scale"]), 6)
        self.assertEqual(info["bytes"], os.path.getsize(DOME))
        # a0 = -0.5 everywhere; a3 spans 0.6 * (-0.5 .. 0.5) (8-bit quantisation allowed).
        self.assertAlmostEqual(info["planes"]["a0"]["min"], -0.5, delta=0.01)
        self.assertAlmostEqual(info["planes"]["a3"]["min"], -0.3, delta=0.01)
        self.assertAlmostEqual(info["planes"]["a3"]["max"], 0.3, delta=0.01)
        self.assertAlmostEqual(info["planes"]["G"]["mean"], 0.5, delta=0.01)

    def test_header_only(self):
        _, out, _ = run("info", DOME, "--header-only", "--json", check=0)
        info = json.loads(out)
        self.assertFalse(info["decoded"])
        self.assertNotIn("planes", info)
        self.assertEqual(info["width"], W)

    def test_rgb(self):
        info = json.loads(run("info", DOME_RGB, "--json", check=0)[1])
        self.assertEqual(info["kind"], "RGB")
        self.assertIn("B.a5", info["planes"])

    def test_corrupt_files(self):
        data = open(DOME, "rb").read()
        truncated = self.path("truncated.ptm")
        with open(truncated, "wb") as f:
            f.write(data[:len(data) - 100])
        self.assertFails("info", truncated, mention=truncated)
        garbage = self.path("garbage.ptm")
        with open(garbage, "wb") as f:
            f.write(b"GIF89a this is not a ptm\n" * 10)
        self.assertFails("info", garbage, mention=garbage)
        self.assertFails("info", garbage, "--header-only", mention=garbage)
        huge = self.path("huge.ptm")
        with open(huge, "wb") as f:
            f.write(b"PTM_1.2\nPTM_FORMAT_LRGB\n60000\n60000\n1 1 1 1 1 1\n0 0 0 0 0 0\n" + b"\0" * 64)
        self.assertFails("info", huge, mention=huge)
        empty = self.path("empty.ptm")
        open(empty, "wb").close()
        self.assertFails("info", empty, mention=empty)


class Test_relight(Tmp):
    def relit(self, light, *extra):
        out = self.path("r.pfm")
        run("relight", DOME, "--light", light, "-o", out, *extra, check=0)
        return read_pfm(out)

    def test_default_mode_matches_polynomial(self):
        for light in ((0.0, 0.0, 1.0), (-0.5, -0.5, 0.7071), (0.6, 0.2, 0.5)):
            n = math.sqrt(sum(c * c for c in light))
            u, v = light[0] / n, light[1] / n
            w, h, c, rows = self.relit(",".join(map(str, light)))
            self.assertEqual((w, h, c), (W, H, 3))
            worst = 0.0
            for y in range(H):
                for x in range(W):
                    a, colour = dome(x, y)
                    for ch in range(3):
                        want = min(1.0, max(0.0, colour[ch] * poly(a, u, v)))
                        worst = max(worst, abs(rows[y][3 * x + ch] - want))
            self.assertLess(worst, 0.02, f"light {light}")  # 8-bit file quantisation

    def test_png_is_rounded_float(self):
        png = self.path("r.png")
        run("relight", DOME, "--light", "0.3,0.4", "-o", png, check=0)
        w, h, c, bits, rows = read_png(png)
        self.assertEqual((w, h, c, bits), (W, H, 3, 8))
        _, _, _, frows = self.relit("0.3,0.4")
        for y in range(H):
            for i in range(3 * W):
                self.assertLessEqual(abs(rows[y][i] - frows[y][i] * 255), 0.5 + 1e-3)

    def test_light_spellings_are_equivalent(self):
        def relit(*args):
            out = self.path("l.png")
            run("relight", DOME, *args, check=0)
            return read_png(out)[4]
        out = self.path("l.png")
        ref = relit("--light=-0.5,-0.5,0.707", "-o", out)
        self.assertEqual(relit("--light", "-0.5,-0.5,0.707", "-o", out), ref)
        self.assertEqual(relit("--light=-0.5,-0.5,0.707", f"--out={out}"), ref)
        self.assertEqual(relit("-o", out, "--light", "-0.5,-0.5,0.707"), ref)
        # Unnormalised, or with z implied: the same direction up to float rounding (one level).
        for args in (["--light", "-1,-1,1.414"], ["--light=-0.5,-0.5"]):
            other = relit(*args, "-o", out)
            worst = max(abs(p - q) for r1, r2 in zip(ref, other) for p, q in zip(r1, r2))
            self.assertLessEqual(worst, 1, args)

    def test_modes(self):
        base = self.relit("0.2,0.1")[3]
        for mode, extra in (("diffuse-gain", ["--gain", "4"]), ("specular", ["--kd", "0.5", "--ks", "0.5",
                                                                                "--exponent", "20"]),
                            ("normals", [])):
            rows = self.relit("0.2,0.1", "--mode", mode, *extra)[3]
            self.assertNotEqual(rows, base, mode)
        # Normals mode shows (n+1)/2 of the surface normal.
        rows = self.relit("0,0,1", "--mode", "normals")[3]
        a, _ = dome(10, 8)
        n = surface_normal(a)
        self.assertAlmostEqual(rows[8][30] * 2 - 1, n[0], delta=0.03)
        self.assertAlmostEqual(rows[8][31] * 2 - 1, n[1], delta=0.03)

    def test_modes_on_hsh(self):
        rti = self.path("dome.rti")
        run("convert", DOME, rti, "--quiet", check=0)  # PTM -> HSH (order 3)
        def relit_png(*extra):
            out = self.path("h.png")
            run("relight", rti, "--light", "0.4,-0.3", "-o", out, *extra, check=0)
            return read_png(out)[4]
        base = relit_png()
        self.assertEqual(relit_png("--mode", "diffuse-gain", "--gain", "1"), base)  # gain 1 = default
        for mode, extra in (("diffuse-gain", ["--gain", "4"]), ("specular", ["--exponent", "20"]), ("normals", [])):
            self.assertNotEqual(relit_png("--mode", mode, *extra), base, mode)
        # Normals mode shows (n+1)/2 of the same normals as `ptmkit normals` (computeNormals).
        normals = self.path("n.png")
        run("normals", rti, "-o", normals, check=0)
        shown, (_, _, _, bits, want) = relit_png("--mode", "normals"), read_png(normals)
        top = (1 << bits) - 1  # the normals command may write 16 bits
        worst = max(abs(p / 255 - q / top) for r1, r2 in zip(shown, want) for p, q in zip(r1, r2))
        self.assertLessEqual(worst, 0.5 / 255 + 0.5 / top + 1e-6)
        out = self.path("x.png")
        self.assertUsage("relight", rti, "--light", "0,0,1", "--mode", "specular", "--gain", "2", "-o", out,
                         mention="--gain")
        self.assertUsage("relight", rti, "--light", "0,0,1", "--mode", "specular", "--exponent", "-1", "-o", out)

    def test_mode_usage_errors(self):
        out = self.path("x.png")
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--mode", "bogus", "-o", out, mention="bogus")
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--gain", "2", "-o", out, mention="--gain")
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--mode", "specular", "--exponent", "-1", "-o", out)
        self.assertUsage("relight", DOME, "-o", out, mention="--sweep")
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--sweep", "4", "-o", out)
        self.assertUsage("relight", DOME, "--light", "0,0,1", "--strip", "-o", out, mention="--sweep")
        self.assertUsage("relight", DOME, "--sweep", "0", "-o", out)
        self.assertUsage("relight", DOME, "--sweep", "4", "--elevation", "95", "-o", out)
        self.assertFalse(os.listdir(self.dir))

    def test_sweep_frames_and_strip(self):
        out = self.path("s.png")
        run("relight", DOME, "--sweep", "4", "--elevation", "30", "-o", out, "--quiet", check=0)
        self.assertEqual(sorted(os.listdir(self.dir)), [f"s_00{i}.png" for i in range(4)])
        frames = [read_png(self.path(f"s_00{i}.png"))[4] for i in range(4)]
        # Frame 0 is lit from the right (azimuth 0), frame 2 from the left: the right rim brightens.
        self.assertGreater(frames[0][8][3 * (W - 1)], frames[2][8][3 * (W - 1)])
        strip = self.path("strip.png")
        run("relight", DOME, "--sweep", "4", "--elevation", "30", "--strip", "-o", strip, check=0)
        w, h, _, _, rows = read_png(strip)
        self.assertEqual((w, h), (4 * W, H))
        for k in range(4):
            self.assertEqual([r[3 * W * k:3 * W * (k + 1)] for r in rows], frames[k])

    def test_threads_do_not_change_result(self):
        a, b = self.path("a.png"), self.path("b.png")
        run("relight", DOME, "--light", "0.1,0.7", "--threads", "1", "-o", a, check=0)
        run("relight", DOME, "--light", "0.1,0.7", "--threads", "3", "-o", b, check=0)
        self.assertEqual(open(a, "rb").read(), open(b, "rb").read())

    def test_ppm(self):
        out = self.path("r.ppm")
        run("relight", DOME, "--light", "0,0,1", "-o", out, check=0)
        with open(out, "rb") as f:
            self.assertEqual(f.read(2), b"P6")


class Test_normals(Tmp):
    def test_png16_and_conventions(self):
        gl, dx = self.path("gl.png"), self.path("dx.png")
        run("normals", DOME, "-o", gl, check=0)
        run("normals", DOME, "-o", dx, "--convention", "dx", check=0)
        w, h, c, bits, rows = read_png(gl)
        self.assertEqual((w, h, c, bits), (W, H, 3, 16))
        drows = read_png(dx)[4]
        for y in range(H):
            for x in range(W):
                a, _ = dome(x, y)
                want = surface_normal(a)
                n = [rows[y][3 * x + k] / 65535 * 2 - 1 for k in range(3)]
                for k in range(3):
                    self.assertAlmostEqual(n[k], want[k], delta=0.02)
                self.assertEqual(drows[y][3 * x], rows[y][3 * x])
                self.assertLessEqual(abs(drows[y][3 * x + 1] - (65535 - rows[y][3 * x + 1])), 1)

    def test_float_output_is_raw_normal(self):
        out = self.path("n.pfm")
        run("normals", DOME, "-o", out, check=0)
        rows = read_pfm(out)[3]
        want = surface_normal(dome(3, 12)[0])
        self.assertAlmostEqual(rows[12][9], want[0], delta=0.02)
        self.assertAlmostEqual(rows[12][10], want[1], delta=0.02)

    def test_usage(self):
        self.assertUsage("normals", DOME, "-o", self.path("n.png"), "--convention", "vulkan", mention="vulkan")
        self.assertUsage("normals", DOME, "-o", self.path("n.png"), "--depth", "12")


def write_black_ptm(path, w=4, h=3):
    """An uncompressed LRGB PTM whose coefficients and colours are all zero."""
    with open(path, "wb") as f:
        f.write(f"PTM_1.2\nPTM_FORMAT_LRGB\n{w}\n{h}\n1 1 1 1 1 1\n0 0 0 0 0 0\n".encode())
        f.write(bytes(w * h * 9))


def png_text(path):
    """The tEXt chunks of a PNG as a dict."""
    with open(path, "rb") as f:
        data = f.read()
    pos, out = 8, {}
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if kind == b"tEXt":
            key, _, value = data[pos + 8:pos + 8 + n].partition(b"\0")
            out[key.decode("latin-1")] = value.decode("latin-1")
        pos += 12 + n
    return out


class Test_height(Tmp):
    def test_float_png_and_mesh(self):
        pfm, png, ply = self.path("h.pfm"), self.path("h.png"), self.path("h.ply")
        run("height", DOME, "-o", pfm, check=0)
        w, h, c, rows = read_pfm(pfm)
        self.assertEqual((w, h, c), (W, H, 1))
        z = [v for row in rows for v in row]
        self.assertAlmostEqual(sum(z) / len(z), 0, delta=1e-3)
        # The dome's normals lean away from its centre: the relief is highest there.
        self.assertGreater(rows[H // 2][W // 2], max(rows[0][0], rows[0][W - 1], rows[H - 1][0], rows[H - 1][W - 1]) + 1)
        run("height", DOME, "-o", png, check=0)
        pw, ph, pc, bits, prow = read_png(png)
        self.assertEqual((pw, ph, pc, bits), (W, H, 1, 16))
        text = png_text(png)
        lo, hi = float(text["ptm:height_min"]), float(text["ptm:height_max"])
        self.assertAlmostEqual(lo, min(z), delta=1e-3)
        self.assertAlmostEqual(hi, max(z), delta=1e-3)
        centre = lo + prow[H // 2][W // 2] / 65535 * (hi - lo)
        self.assertAlmostEqual(centre, rows[H // 2][W // 2], delta=1e-3 * (hi - lo) + 1e-4)
        run("height", DOME, "-o", ply, "--step", "4", check=0)
        with open(ply, "rb") as f:
            head = f.read(300).decode("latin-1")
        # Columns 0,4,8,12,16,19 and rows 0,4,8,12,15: 30 vertices, 5 x 4 cells of 2 triangles.
        self.assertIn("format binary_little_endian 1.0", head)
        self.assertIn("element vertex 30\n", head)
        self.assertIn("element face 40\n", head)

    def test_tile_on_a_texture_that_does_not_tile(self):
        code, _, err = run("height", DOME, "--tile", "-o", self.path("h.pfm"))
        self.assertEqual(code, 0, err)
        self.assertIn("does not tile", err)

    def test_bad_masks_and_usage(self):
        empty = self.path("m.pgm")
        with open(empty, "wb") as f:
            f.write(f"P5\n{W} {H}\n255\n".encode() + bytes(W * H))
        out = self.path("h.pfm")
        self.assertFails("height", DOME, "--mask", empty, "-o", out, mention="mask leaves no pixel")
        small = self.path("s.pgm")
        with open(small, "wb") as f:
            f.write(b"P5\n3 3\n255\n" + bytes([255] * 9))
        self.assertFails("height", DOME, "--mask", small, "-o", out, mention="s.pgm")
        self.assertFalse(os.path.exists(out))
        self.assertUsage("height", DOME, "-o", self.path("h.ply"), "--step", "0")
        self.assertUsage("height", DOME, "-o", self.path("h.obj"))


class Test_material(Tmp):
    def test_gltf_and_glb(self):
        out = self.path("m.gltf")
        run("material", DOME, "-o", out, check=0)
        with open(out) as f:
            doc = json.load(f)
        self.assertEqual(doc["asset"]["version"], "2.0")
        uris = [img["uri"] for img in doc["images"]]
        self.assertEqual(uris, ["m_basecolor.png", "m_normal.png", "m_orm.png"])
        for uri in uris + [doc["materials"][0]["extras"]["heightTexture"]]:
            self.assertEqual(read_png(self.path(uri))[:2], (W, H), uri)
        self.assertEqual(doc["materials"][0]["pbrMetallicRoughness"]["metallicFactor"], 0)
        glb = self.path("m.glb")
        run("material", DOME, "-o", glb, check=0)
        with open(glb, "rb") as f:
            magic, version, length = struct.unpack("<4sII", f.read(12))
        self.assertEqual((magic, version, length), (b"glTF", 2, os.path.getsize(glb)))

    def test_folder_of_maps_and_refusals(self):
        folder = self.path("maps")
        run("material", DOME, "-o", folder + "/", check=0)
        names = sorted(os.listdir(folder))
        self.assertEqual(names, ["ao.png", "basecolor.png", "height.png", "normal.png", "roughness.png"])
        run("material", DOME, "-o", folder, check=0)  # its own maps are replaced
        other = os.path.join(folder, "notes.txt")
        with open(other, "w") as f:
            f.write("mine")
        before = {n: os.path.getmtime(os.path.join(folder, n)) for n in names}
        self.assertFails("material", DOME, "-o", folder, mention="other files")
        self.assertEqual({n: os.path.getmtime(os.path.join(folder, n)) for n in names}, before)
        with open(other) as f:
            self.assertEqual(f.read(), "mine")

    def test_bad_input(self):
        black = self.path("black.ptm")
        write_black_ptm(black)
        out = self.path("b.gltf")
        self.assertFails("material", black, "-o", out, mention="no pixel reflects light")
        self.assertFalse(os.path.exists(out))
        self.assertUsage("material", DOME, "-o", self.path("m.gltf"), "--convention", "dx", mention="gl")
        self.assertUsage("material", DOME, "-o", self.path("m.fbx"))

    def test_synth_material_in_one_step(self):
        out, mat = self.path("t.ptm"), self.path("t.glb")
        run("synth", DOME, "--size", "32x32", "--block", "8", "--tile", "-o", out, "--material", mat, "--quiet", check=0)
        self.assertTrue(os.path.getsize(mat) > 0)
        self.assertTrue(os.path.exists(self.path("t_height.png")))


class Test_albedo(Tmp):
    def test_peak_is_colour_times_maximum(self):
        out = self.path("a.pfm")
        run("albedo", DOME, "-o", out, check=0)
        rows = read_pfm(out)[3]
        for y in range(0, H, 3):
            for x in range(0, W, 3):
                a, colour = dome(x, y)
                peak = 0.8 + (a[3] ** 2 + a[4] ** 2) / 2
                for c in range(3):
                    self.assertAlmostEqual(rows[y][3 * x + c], min(1, colour[c] * peak), delta=0.02)

    def test_mean_and_front(self):
        mean, front = self.path("m.pfm"), self.path("f.pfm")
        run("albedo", DOME, "-o", mean, "--method", "mean", check=0)
        run("albedo", DOME, "-o", front, "--method", "front", check=0)
        a, colour = dome(5, 5)
        self.assertAlmostEqual(read_pfm(mean)[3][5][15], colour[0] * (0.8 - 0.25), delta=0.02)
        self.assertAlmostEqual(read_pfm(front)[3][5][15], colour[0] * 0.8, delta=0.02)

    def test_png_and_rgb_input(self):
        out = self.path("a.png")
        run("albedo", DOME_RGB, "-o", out, check=0)
        self.assertEqual(read_png(out)[:4], (W, H, 3, 8))
        self.assertUsage("albedo", DOME, "-o", out, "--method", "median", mention="median")


class Test_convert(Tmp):
    def info(self, path):
        return json.loads(run("info", path, "--json", check=0)[1])

    def relit(self, path, light="0.3,-0.2"):
        out = self.path("cmp.pfm")
        run("relight", path, "--light", light, "-o", out, check=0)
        return read_pfm(out)[3]

    def assertSameRelit(self, p, q, delta):
        for light in ("0,0,1", "0.3,-0.2", "-0.6,0.5"):
            a, b = self.relit(p, light), self.relit(q, light)
            worst = max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb))
            self.assertLess(worst, delta, f"{p} vs {q} at {light}")

    def test_variants(self):
        rgb, jpg, v11 = self.path("rgb.ptm"), self.path("j.ptm"), self.path("v11.ptm")
        run("convert", DOME, rgb, "--format", "rgb", check=0)
        self.assertEqual(self.info(rgb)["format"], "PTM_FORMAT_RGB")
        self.assertSameRelit(DOME, rgb, 0.02)
        run("convert", DOME, jpg, "--jpeg", "90", check=0)
        info = self.info(jpg)
        self.assertEqual((info["format"], info["jpeg_quality"]), ("PTM_FORMAT_JPEG_LRGB", 90))
        self.assertSameRelit(DOME, jpg, 0.08)
        run("convert", DOME, v11, "--version", "PTM_1.1", check=0)
        self.assertEqual(self.info(v11)["version"], "PTM_1.1")
        self.assertSameRelit(DOME, v11, 0.01)

    def test_keeps_input_variant(self):
        jpg, again = self.path("j.ptm"), self.path("again.ptm")
        run("convert", DOME, jpg, "--format", "jpeg-lrgb", "--jpeg", "80", check=0)
        run("convert", jpg, again, check=0)
        info = self.info(again)
        self.assertEqual((info["format"], info["jpeg_quality"]), ("PTM_FORMAT_JPEG_LRGB", 80))

    def test_rgb_to_lrgb_fit(self):
        out = self.path("l.ptm")
        run("convert", DOME_RGB, out, "--format", "lrgb", "--quiet", check=0)
        self.assertEqual(self.info(out)["kind"], "LRGB")
        # dome_rgb is colour x polynomial exactly, so the LRGB fit reproduces it.
        self.assertSameRelit(DOME_RGB, out, 0.03)
        one, three = self.path("t1.ptm"), self.path("t3.ptm")
        run("convert", DOME_RGB, one, "--format", "lrgb", "--threads", "1", "--lights", "40", check=0)
        run("convert", DOME_RGB, three, "--format", "lrgb", "--threads", "3", "--lights", "40", check=0)
        self.assertEqual(open(one, "rb").read(), open(three, "rb").read())

    def test_usage(self):
        out = self.path("o.ptm")
        self.assertUsage("convert", DOME, out, "--format", "lum", mention="lum")
        self.assertUsage("convert", DOME, out, "--format", "lrgb", "--jpeg", "90", mention="--jpeg")
        self.assertUsage("convert", DOME, out, "--jpeg", "0")
        self.assertUsage("convert", DOME, out, "--version", "PTM_2.0")
        self.assertUsage("convert", DOME, self.path("o.png"), mention="OUT writes .ptm, .rti, .exr, .tif or .tiff")
        self.assertUsage("convert", DOME, out, "--lights", "3")
        self.assertFalse(os.listdir(self.dir))


class Test_formats(Tmp):
    """EXR/TIFF through the OpenImageIO bridge module."""

    @classmethod
    def setUpClass(cls):
        with tempfile.TemporaryDirectory() as d:  # loading OpenImageIO is slow: probe once
            code, _, err = run("convert", DOME, os.path.join(d, "probe.exr"))
        if code != 0 and "bridge" in err:
            raise unittest.SkipTest("OpenImageIO bridge not built: " + err.strip())

    def test_coefficient_exr_and_tiff_round_trip(self):
        for ext, src in (("exr", DOME), ("tif", DOME_RGB)):
            img, back = self.path(f"c.{ext}"), self.path("back.ptm")
            run("convert", src, img, check=0)
            info = json.loads(run("info", img, "--json", check=0)[1])
            self.assertEqual(info["format"], "coefficient image")
            original = json.loads(run("info", src, "--json", check=0)[1])
            self.assertEqual(info["kind"], original["kind"])
            # The image holds the decoded floats exactly.
            self.assertEqual(info["planes"], original["planes"])
            run("convert", img, back, check=0)
            b = json.loads(run("info", back, "--json", check=0)[1])["planes"]
            for name, stats in original["planes"].items():
                for stat in ("min", "max", "mean"):
                    self.assertAlmostEqual(stats[stat], b[name][stat], delta=0.01, msg=f"{ext} {name}")

    def test_relight_and_normals_exr(self):
        exr, pfm = self.path("r.exr"), self.path("r.pfm")
        run("relight", DOME, "--light", "0.2,0.3", "-o", exr, check=0)
        run("relight", DOME, "--light", "0.2,0.3", "-o", pfm, check=0)
        self.assertGreater(os.path.getsize(exr), 0)
        # A relit EXR is a 3-channel picture, not a coefficient image: info refuses it by name.
        self.assertFails("info", exr, mention="r.exr")
        run("normals", DOME, "-o", self.path("n.exr"), check=0)
        coeffs = self.path("c.exr")
        run("convert", DOME, coeffs, check=0)
        self.assertEqual(read_pfm(pfm)[3], self.relit_via(coeffs))

    def relit_via(self, path):
        out = self.path("via.pfm")
        run("relight", path, "--light", "0.2,0.3", "-o", out, check=0)
        return read_pfm(out)[3]

    def test_module_search_paths(self):
        """The bridge is found beside the binary, in the install layout, or through the variable."""
        import shutil
        module = os.environ.get("PTMKIT_BRIDGE_MODULE")
        if not module:
            self.skipTest("bridge module path not given")
        prefix = self.path("prefix")
        libdir = os.path.normpath(os.path.join(prefix, "bin", os.environ.get("PTMKIT_BIN_TO_LIB", "../lib"), "ptmkit"))
        os.makedirs(os.path.join(prefix, "bin"))
        os.makedirs(libdir)
        binary = shutil.copy(BIN, os.path.join(prefix, "bin"))
        out = self.path("o.exr")
        env = {k: v for k, v in os.environ.items() if k != "PTMKIT_OIIO_BRIDGE"}
        p = subprocess.run([binary, "convert", DOME, out], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 1)
        self.assertIn("bridge", p.stderr)
        self.assertFalse(os.path.exists(out))
        p = subprocess.run([binary, "convert", DOME, out], capture_output=True, text=True,
                           env={**env, "PTMKIT_OIIO_BRIDGE": module})
        self.assertEqual(p.returncode, 0, p.stderr)
        os.remove(out)
        shutil.copy(module, libdir)
        p = subprocess.run([binary, "convert", DOME, out], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(os.path.exists(out))

    def test_bad_coefficient_image(self):
        rgb = self.path("rgb.exr")
        run("relight", DOME, "--light", "0,0,1", "-o", rgb, check=0)
        self.assertFails("convert", rgb, self.path("x.ptm"), mention="rgb.exr")
        junk = self.path("junk.exr")
        with open(junk, "wb") as f:
            f.write(b"\x76\x2f\x31\x01" + b"\xff" * 100)
        self.assertFails("convert", junk, self.path("x.ptm"), mention="junk.exr")


class Test_atomic(Tmp):
    def test_failed_write_leaves_nothing(self):
        # JPEG PTMs need a width divisible by 4: the writer fails after the input was read.
        out = self.path("o.ptm")
        self.assertFails("convert", ODD, out, "--format", "jpeg-lrgb", mention="o.ptm")
        self.assertEqual(os.listdir(self.dir), [])

    def test_failed_write_keeps_old_file(self):
        out = self.path("o.ptm")
        with open(out, "wb") as f:
            f.write(b"previous contents")
        self.assertFails("convert", ODD, out, "--format", "jpeg-lrgb", mention="o.ptm")
        self.assertEqual(open(out, "rb").read(), b"previous contents")
        self.assertEqual(os.listdir(self.dir), ["o.ptm"])

    def test_unwritable_folder(self):
        if os.geteuid() == 0:
            self.skipTest("running as root: permissions are not enforced")
        ro = self.path("ro")
        os.mkdir(ro, 0o555)
        self.assertFails("relight", DOME, "--light", "0,0,1", "-o", os.path.join(ro, "x.png"), mention="x.png")
        self.assertEqual(os.listdir(ro), [])


class Test_startup(unittest.TestCase):
    def test_version_names_the_simd_level_and_honours_the_cap(self):
        def version(level):
            env = {**os.environ, "PTMKIT_SIMD": level}
            return subprocess.run([BIN, "--version"], capture_output=True, text=True, env=env)
        p = version("")
        m = re.search(r"^simd: (scalar|sse4|avx2|avx512) \(available:((?: (?:scalar|sse4|avx2|avx512))+)\)$", p.stdout, re.M)
        self.assertIsNotNone(m, p.stdout)
        self.assertEqual(version("scalar").stdout.splitlines()[-1].split()[1], "scalar")
        best = m.group(1)
        self.assertEqual(version("avx512").stdout.splitlines()[-1].split()[1], best)  # a cap, never a raise
        bad = version("avx9")
        self.assertEqual(bad.returncode, 0)
        self.assertIn("PTMKIT_SIMD=avx9", bad.stderr)
        self.assertEqual(bad.stdout.splitlines()[-1].split()[1], best)

    def test_version_timing(self):
        code, out, _ = run("--version")
        self.assertEqual(code, 0)
        self.assertRegex(out, r"^ptmkit \d+\.\d+")
        times = []
        for _ in range(30):
            t0 = time.perf_counter()
            subprocess.run([BIN, "--version"], capture_output=True, check=True)
            times.append(time.perf_counter() - t0)
        times.sort()
        # Reported, not asserted: the machine is shared (target: <= 30 ms).
        print(f"\nptmkit --version: median {1000 * times[15]:.1f} ms, min {1000 * times[0]:.1f} ms "
              f"over 30 runs (target <= 30 ms)", file=sys.stderr)

    def test_binary_does_not_link_openimageio(self):
        out = subprocess.run(["ldd", BIN], capture_output=True, text=True).stdout
        self.assertNotIn("OpenImageIO", out)


class RealData(Tmp):
    """Base of the tests on the shared real data (decorate subclasses with `needs_data`)."""
    def data(self, rel):
        p = os.path.join(DATA, rel)
        if not os.path.exists(p):
            missing_data(self, f"PTMKIT_TEST_DATA has no {rel}")
        return p


def missing_data(test, message):
    """Skips `test` for missing real data, or fails it under PTMKIT_REQUIRE_DATA=1."""
    if REQUIRE_DATA:
        test.fail(message + " (PTMKIT_REQUIRE_DATA=1)")
    test.skipTest(message)


# Under PTMKIT_REQUIRE_DATA=1 the decorated tests run and fail on the first missing file.
needs_data = unittest.skipUnless(REQUIRE_DATA or (DATA and os.path.isdir(DATA)),
                                 "PTMKIT_TEST_DATA not set: real-data tests skipped")


@needs_data
class Test_realdata(RealData):

    def test_tablet(self):
        tablet = self.data("ptm/tablet1.ptm")
        info = json.loads(run("info", tablet, "--json", check=0)[1])
        self.assertEqual((info["width"], info["height"]), (512, 512))
        self.assertEqual((info["format"], info["jpeg_quality"]), ("PTM_FORMAT_JPEG_LRGB", 95))
        self.assertEqual(info["header_bytes"], 283)
        self.assertEqual(len(info["jpeg_planes"]["rank"]), 9)
        out = self.path("t.png")
        run("relight", tablet, "--light", "-0.5,0.5", "-o", out, check=0)
        self.assertEqual(read_png(out)[:3], (512, 512, 3))
        conv = self.path("t.ptm")
        run("convert", tablet, conv, "--format", "lrgb", check=0)
        self.assertEqual(json.loads(run("info", conv, "--json", check=0)[1])["format"], "PTM_FORMAT_LRGB")

    def test_vase(self):
        vase = self.data("rti/vase.rti")
        info = json.loads(run("info", vase, "--json", check=0)[1])
        self.assertEqual((info["width"], info["height"]), (320, 470))
        out = self.path("v.png")
        run("relight", vase, "--light", "0.3,0.3", "-o", out, check=0)
        for mode in ("diffuse-gain", "specular", "normals"):  # every mode on HSH
            run("relight", vase, "--light", "0.3,0.3", "--mode", mode, "-o", self.path(mode + ".png"), check=0)
            self.assertEqual(read_png(self.path(mode + ".png"))[:3], (320, 470, 3))
        run("normals", vase, "-o", self.path("n.png"), check=0)  # HSH normals (computeNormals)
        self.assertEqual(read_png(self.path("n.png"))[:3], (320, 470, 3))
        self.assertEqual(read_png(out)[:3], (320, 470, 3))
        conv = self.path("v.ptm")
        run("convert", vase, conv, "--quiet", check=0)
        self.assertEqual(json.loads(run("info", conv, "--json", check=0)[1])["kind"], "RGB")
        # The fitted PTM relights like the HSH original (a biquadratic cannot follow every highlight).
        for light in ("-0.5,0.5", "0.2,-0.1"):
            a, b = self.path("a.pfm"), self.path("b.pfm")
            run("relight", vase, "--light", light, "-o", a, check=0)
            run("relight", conv, "--light", light, "-o", b, check=0)
            ra, rb = read_pfm(a)[3], read_pfm(b)[3]
            diffs = [abs(x - y) for r1, r2 in zip(ra, rb) for x, y in zip(r1, r2)]
            self.assertLess(sum(diffs) / len(diffs), 0.025, light)


if __name__ == "__main__":
    unittest.main()
