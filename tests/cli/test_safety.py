#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The ptmkit commands never lose a user's data (docs/cli.md, "Inputs are never outputs"): one case per
failing case of the safety review, each asserting the exit code, the message and that every input's
bytes are unchanged (hashed before and after); corrupt photos fail naming the file; writers killed at
random moments leave no temporary file and the earlier output intact.

Run by CTest with the environment of test_cli.py (Test_safety, Test_interrupt; Test_interrupt_long has
label long). Photos are rendered here (test_pipeline's dome capture and chrome sphere).
"""
import hashlib
import os
import random
import shutil
import signal
import struct
import subprocess
import sys
import time
import unittest
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_cli import BIN, DATA, DOME, missing_data, run  # noqa: E402
from test_pipeline import TEXTURE, Capture, hemisphere_lights, render_sphere, write_lp, write_png  # noqa: E402


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def png_chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def write_png16(path, w, h, value):
    """A flat 16-bit RGB PNG."""
    raw = b"".join(b"\0" + struct.pack(">H", value) * (3 * w) for _ in range(h))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0))
                + png_chunk(b"IDAT", zlib.compress(raw)) + png_chunk(b"IEND", b""))


def write_png_header_only(path, w, h):
    """A PNG whose header claims w x h RGB pixels, with (almost) no image data."""
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) + png_chunk(b"IEND", b""))


def tiff_gray(w, h, pixels, keep=None):
    """Uncompressed 8-bit gray TIFF, directory before its single strip; keep = bytes of the strip kept."""
    entries = [(256, 4, w), (257, 4, h), (258, 3, 8), (259, 3, 1), (262, 3, 1), (273, 4, 0), (277, 3, 1),
               (278, 4, h), (279, 4, w * h)]
    data_offset = 8 + 2 + 12 * len(entries) + 4
    out = b"II*\0" + struct.pack("<IH", 8, len(entries))
    for tag, kind, value in entries:
        value = data_offset if tag == 273 else value
        out += struct.pack("<HHI", tag, kind, 1) + (struct.pack("<HH", value, 0) if kind == 3 else struct.pack("<I", value))
    data = bytes(pixels)
    return out + struct.pack("<I", 0) + (data if keep is None else data[:keep])


class Guarded(Capture):
    """Cases run with every input hashed before and compared after."""

    def refused(self, args, inputs, code=2, mention=(), absent=()):
        """Runs ptmkit; asserts the exit code, that each `mention` is in stderr, that no input's bytes
        changed and that the `absent` files were not created. Returns stderr."""
        before = {p: digest(p) for p in inputs}
        got, _, err = run(*args)
        self.assertEqual(got, code, f"{args}: {err}")
        for m in ([mention] if isinstance(mention, str) else mention):
            self.assertIn(m, err, f"{args}")
        for p in inputs:
            self.assertEqual(digest(p), before[p], f"{args}: input {p} changed")
        for p in absent:
            self.assertFalse(os.path.exists(p), f"{args}: {p} was written")
        self.assertFalse([f for f in os.listdir(self.dir) if ".tmp-" in f])
        return err

    def capture(self):
        d, lp, lights = self.make_capture()
        photos = sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".png"))
        return d, lp, photos

    def sphere(self, n=8, w=48, h=40):
        d = self.path("chrome")
        os.makedirs(d)
        cx, cy, r = w / 2, h / 2, min(w, h) / 2 - 3
        for i, l in enumerate(hemisphere_lights(n, min_elev=40.0)):
            write_png(os.path.join(d, f"ball.{i}.png"), w, h, 1, render_sphere(w, h, cx, cy, r, l))
        mask = [255 if (x + 0.5 - cx) ** 2 + (y + 0.5 - cy) ** 2 <= r * r else 0 for y in range(h) for x in range(w)]
        write_png(os.path.join(d, "ball.mask.png"), w, h, 1, mask)
        return d, sorted(os.path.join(d, f) for f in os.listdir(d))

    def exr(self, ptm, name):
        """A coefficient EXR of `ptm` (skips when the OpenImageIO bridge is not built)."""
        out = self.path(name)
        code, _, err = run("convert", ptm, out)
        if code != 0 and "bridge" in err:
            self.skipTest("OpenImageIO bridge not built: " + err.strip())
        self.assertEqual(code, 0, err)
        return out


class Test_safety(Guarded):
    # ---- inputs are never outputs: one case per way an input could be overwritten ----
    def test_fit_output_is_a_photo(self):
        d, lp, photos = self.capture()
        self.refused(("fit", d, "--lp", lp, "-o", photos[0]), photos + [lp],
                     mention=["-o '" + photos[0] + "' is the same file as the input photo"])

    def test_fit_output_or_error_image_is_an_input(self):
        d, lp, photos = self.capture()
        self.refused(("fit", d, "--lp", lp, "-o", lp), photos + [lp], mention="same file as the input .lp")
        out = self.path("o.ptm")
        self.refused(("fit", d, "--lp", lp, "-o", out, "--error-image", photos[5]), photos + [lp],
                     mention=["--error-image '" + photos[5] + "'", "input photo"], absent=[out])
        # The same photo through another spelling of its path, a hard link and a symlink.
        other = os.path.join(d, "..", os.path.basename(d), os.path.basename(photos[2]))
        self.refused(("fit", "--lp", lp, "-o", out, "--error-image", other), photos + [lp], mention="input photo")
        os.link(photos[3], self.path("hard.png"))
        self.refused(("fit", "--lp", lp, "-o", out, "--error-image", self.path("hard.png")), photos + [lp],
                     mention="input photo")
        os.symlink(photos[4], self.path("sym.png"))
        self.refused(("fit", "--lp", lp, "-o", out, "--error-image", self.path("sym.png")), photos + [lp],
                     mention="input photo")

    def test_lights_output_or_diagnostic_is_a_photo_or_the_mask(self):
        d, files = self.sphere()
        lp = self.path("l.lp")
        self.refused(("lights", "--sphere", d, "-o", os.path.join(d, "ball.3.png")), files,
                     mention="is the same file as the input photo")
        self.refused(("lights", "--sphere", d, "-o", self.path("l.txt")), files, mention="-o writes .lp, not .txt")
        self.refused(("lights", "--sphere", d, "-o", os.path.join(d, "ball.3.lp"), "--diagnostic",
                      os.path.join(d, "ball.mask.png")), files, mention="is the same file as the input mask")
        self.refused(("lights", "--sphere", d, "-o", lp, "--diagnostic", os.path.join(d, "ball.2.png")), files,
                     mention="is the same file as the input photo", absent=[lp])

    def test_synth_map_is_the_example_or_the_output(self):
        ex = self.exr(TEXTURE, "ex.exr")
        out = self.path("s.ptm")
        self.refused(("synth", ex, "--size", "80x80", "--block", "16", "-o", out, "--map", ex), [ex],
                     mention=["--map '" + ex + "' is the same file as the input example"], absent=[out])
        s = self.path("s.exr")
        self.refused(("synth", TEXTURE, "--size", "80x80", "--block", "16", "-o", s, "--map", s), [TEXTURE],
                     mention="are the same file", absent=[s])

    def test_normals_and_convert_onto_their_input(self):
        c = self.exr(DOME, "c.exr")
        self.refused(("normals", c, "-o", c), [c], mention="is the same file as the input")
        t = self.path("t.ptm")
        with open(t, "wb") as f, open(DOME, "rb") as src:
            f.write(src.read())
        self.refused(("convert", t, t), [t], mention="OUT '" + t + "' is the same file as the input IN")
        self.refused(("convert", t, os.path.join(self.dir, ".", "t.ptm")), [t], mention="same file")
        os.link(t, self.path("t2.ptm"))
        self.refused(("convert", t, self.path("t2.ptm")), [t], mention="same file")
        for cmd in (("relight", t, "--light", "0,0,1", "-o"), ("albedo", t, "-o")):
            self.refused(cmd + (t,), [t], mention="is the same file as the input FILE")
        # An output that merely shares the folder is fine.
        run("convert", t, self.path("t3.ptm"), check=0)

    def test_fit_output_extension_is_honoured_or_refused(self):
        d, lp, photos = self.capture()
        self.refused(("fit", d, "--lp", lp, "-o", self.path("x.png")), photos + [lp],
                     mention="-o writes .ptm, .exr, .tif or .tiff, not .png", absent=[self.path("x.png")])
        self.refused(("fit", d, "--lp", lp, "-o", self.path("x.exr"), "--jpeg", "90"), photos + [lp],
                     mention="-o writes .ptm, not .exr")
        x = self.path("x.exr")
        code, _, err = run("fit", d, "--lp", lp, "-o", x, "--quiet")
        if code != 0 and "bridge" in err:
            self.skipTest("OpenImageIO bridge not built")
        self.assertEqual(code, 0, err)
        with open(x, "rb") as f:
            self.assertEqual(f.read(4), b"\x76\x2f\x31\x01")  # an OpenEXR file, not PTM bytes
        self.assertIn('"kind": "LRGB"', run("info", x, "--json", check=0)[1])

    def test_every_output_extension_lists_what_the_option_writes(self):
        t = DOME
        cases = [(("relight", t, "--light", "0,0,1", "-o", "x.jpg"), "-o writes .png, .ppm, .pgm, .pfm, .exr, .tif or .tiff"),
                 (("normals", t, "-o", "x.ptm"), "-o writes .png"),
                 (("albedo", t, "-o", "x"), "(the name has no extension)"),
                 (("convert", t, "x.png"), "OUT writes .ptm, .rti, .exr, .tif or .tiff"),
                 (("synth", TEXTURE, "--size", "80x80", "-o", "x.png"), "-o writes .ptm, .exr, .tif or .tiff"),
                 (("apply-map", "m.exr", t, "-o", "x.png"), "-o writes .ptm, .exr, .tif or .tiff"),
                 (("apply-map", "m.exr", "in.png", "-o", "x.ptm"), "-o writes .png")]
        for args, mention in cases:
            err = self.refused(args, [t], mention=mention)
            self.assertNotIn("unsupported input", err)  # outputs are not called inputs

    def test_synth_unsupported_map_is_refused_before_the_work(self):
        out = self.path("s.ptm")
        start = time.monotonic()
        self.refused(("synth", TEXTURE, "--size", "512x512", "--block", "16", "-o", out, "--map", self.path("m.png")),
                     [TEXTURE], mention="--map writes .pfm, .exr, .tif or .tiff, not .png", absent=[out])
        self.assertLess(time.monotonic() - start, 5)

    def test_apply_map_checks_the_example_size(self):
        m, out = self.path("m.exr"), self.path("s.ptm")
        code, _, err = run("synth", TEXTURE, "--size", "80x80", "--block", "16", "-o", out, "--map", m, "--quiet")
        if code != 0 and "bridge" in err:
            self.skipTest("OpenImageIO bridge not built")
        self.assertEqual(code, 0, err)
        big = self.path("big.ptm")
        run("synth", TEXTURE, "--size", "128x128", "--block", "16", "-o", big, "--quiet", check=0)
        res = self.path("r.ptm")
        self.refused(("apply-map", m, big, "-o", res), [m, big], mention=["made from a 64x64 example", "128x128"],
                     absent=[res])
        run("apply-map", m, TEXTURE, "-o", res, check=0)  # the example's own size works

    # ---- corrupt photos fail the fit, naming the file ----
    def corrupt_one(self, damage, mention):
        d, lp, photos = self.capture()
        bad = photos[4]
        with open(bad, "rb") as f:
            data = bytearray(f.read())
        damage(data)
        with open(bad, "wb") as f:
            f.write(data)
        out = self.path("o.ptm")
        self.refused(("fit", d, "--lp", lp, "-o", out), photos + [lp], code=1, mention=[bad, mention], absent=[out])
        return bad

    def test_png_crc_error_fails_the_fit(self):
        def flip(data):
            i = data.find(b"IDAT")
            n = struct.unpack(">I", data[i - 4:i])[0]
            data[i + 4 + n] ^= 0x55  # the IDAT chunk's CRC: the data still inflates, the check fails
        self.corrupt_one(flip, "CRC error")

    def test_truncated_png_fails_the_fit(self):
        def cut(data):
            del data[len(data) * 2 // 3:]
        self.corrupt_one(cut, "corrupt PNG")

    def test_short_tiff_strip_fails_the_fit(self):
        d = self.path("tif")
        os.makedirs(d)
        w, h = 24, 16
        lights = hemisphere_lights(8)
        for i in range(8):
            with open(os.path.join(d, f"p{i}.tif"), "wb") as f:
                f.write(tiff_gray(w, h, [(x * 5 + y * 3 + i * 17) % 256 for y in range(h) for x in range(w)],
                                  keep=w * h // 2 if i == 5 else None))
        lp = os.path.join(d, "l.lp")
        write_lp(lp, [(f"p{i}.tif", l) for i, l in enumerate(lights)])
        photos = [os.path.join(d, f"p{i}.tif") for i in range(8)]
        self.refused(("fit", "--lp", lp, "-o", self.path("o.ptm")), photos + [lp], code=1,
                     mention=[photos[5], "corrupt TIFF"])

    def test_corrupt_jpeg_fails_the_fit(self):
        try:
            import cv2  # noqa: F401  (only to write JPEG photos; the decoder tests cover JPEG without it)
            import numpy
        except ImportError:
            self.skipTest("python cv2 not available: corrupt JPEG photos covered by test_photo_io (tests/photo_io)")
        d = self.path("jpg")
        os.makedirs(d)
        rng = numpy.random.RandomState(3)
        lights = hemisphere_lights(8)
        for i in range(8):
            cv2.imwrite(os.path.join(d, f"p{i}.jpg"), (rng.rand(48, 64, 3) * 255).astype(numpy.uint8))
        lp = os.path.join(d, "l.lp")
        write_lp(lp, [(f"p{i}.jpg", l) for i, l in enumerate(lights)])
        photos = [os.path.join(d, f"p{i}.jpg") for i in range(8)]
        good = open(photos[3], "rb").read()
        for data, mention in ((good[:len(good) // 2], "Premature end of JPEG file"),
                              (good[:len(good) // 2] + bytes(200) + good[len(good) // 2 + 200:], "Corrupt JPEG data")):
            with open(photos[3], "wb") as f:
                f.write(data)
            self.refused(("fit", "--lp", lp, "-o", self.path("o.ptm")), photos + [lp], code=1,
                         mention=[photos[3], mention])

    def test_corrupt_sphere_photo_fails_lights(self):
        d, files = self.sphere()
        bad = os.path.join(d, "ball.2.png")
        with open(bad, "rb") as f:
            data = f.read()
        with open(bad, "wb") as f:
            f.write(data[:len(data) // 2])
        lp = self.path("l.lp")
        self.refused(("lights", "--sphere", d, "-o", lp), files, code=1, mention=[bad, "corrupt PNG"], absent=[lp])

    # ---- everything validated before the work; usage errors exit 2 with the option's spelling ----
    def test_synth_range_errors_are_usage_errors(self):
        out = self.path("s.ptm")
        for option, value, mention in (("--colour-weight", "-1", "--colour-weight: colour weight"),
                                       ("--block", "1", "--block: block size"),
                                       ("--block", "100", "--block: block size 100 is larger"),
                                       ("--overlap", "40", "--overlap:"),
                                       ("--feather", "99", "--feather:"),
                                       ("--tolerance", "-1", "--tolerance:")):
            err = self.refused(("synth", TEXTURE, "--size", "80x80", "--block", "32", option, value, "-o", out),
                               [TEXTURE], mention=mention, absent=[out])
            self.assertNotIn("colourWeight", err)
        self.refused(("synth", TEXTURE, "--size", "8x8", "-o", out), [TEXTURE], mention="--size:")

    def test_fit_and_lights_ranges_are_usage_errors(self):
        d, lp, photos = self.capture()
        self.refused(("fit", d, "--lp", lp, "--trim", "3", "-o", self.path("o.ptm")), photos + [lp],
                     mention="--trim/--trim-dark/--trim-bright: leaving out 3 dark and 3 bright samples of 10")
        s, files = self.sphere()
        self.refused(("lights", "--sphere", s, "--min-contrast", "2", "-o", self.path("l.lp")), files,
                     mention="--min-contrast")

    # ---- messages ----
    def test_mixed_sample_depths_are_named(self):
        d, lp, photos = self.capture()
        write_png16(photos[6], self.PW, self.PH, 30000)
        self.refused(("fit", d, "--lp", lp, "-o", self.path("o.ptm")), photos + [lp], code=1,
                     mention=["8-bit", "16-bit", photos[6]])

    def test_huge_photo_headers_are_refused_against_the_file(self):
        # photo_io checks a PNG's declared size against what its bytes can inflate to.
        d, lp, photos = self.capture()
        for p in photos:
            write_png_header_only(p, 65000, 65000)
        err = self.refused(("fit", d, "--lp", lp, "-o", self.path("o.ptm")), photos + [lp], code=1,
                           mention=["65000 x 65000", "cannot be held", photos[0]])
        self.assertNotIn("bad_alloc", err)

    def test_wrong_size_mask_is_one_error(self):
        d, files = self.sphere()
        mask = os.path.join(d, "ball.mask.png")
        write_png(mask, 20, 20, 1, [255] * 400)
        files = sorted(os.path.join(d, f) for f in os.listdir(d))
        err = self.refused(("lights", "--sphere", d, "-o", self.path("l.lp")), files, code=1,
                           mention=["the mask is 20x20 but the photos are 48x40", mask])
        self.assertEqual(len(err.strip().splitlines()), 1, err)

    def test_no_doubled_command_prefix(self):
        for args, mention in ((("relight", DOME, "--light", "0,0,1"), "ptmkit relight: missing required option --out"),
                              (("relight", DOME, "--nope"), "ptmkit relight: unknown option '--nope'"),
                              (("relight", "--light", "0,0,1", "-o", "x.png"), "ptmkit relight: expected one FILE"),
                              (("fit", "--lp"), "ptmkit fit: option --lp needs a value"),
                              (("fit", "-o", "x.ptm"), "ptmkit fit: missing --lp")):
            err = self.refused(args, [DOME], mention=mention)
            self.assertNotIn(f"{args[0]}: {args[0]}:", err)

    def test_lp_line_with_three_fields(self):
        d, lp, photos = self.capture()
        with open(lp) as f:
            lines = f.read().splitlines()
        lines[2] = " ".join(lines[2].split()[:3])
        with open(lp, "w") as f:
            f.write("\n".join(lines) + "\n")
        err = self.refused(("fit", d, "--lp", lp, "-o", self.path("o.ptm")), photos + [lp], code=1,
                           mention=["line 3: expected 'name x y z'", lines[2]])
        self.assertNotIn("is not a number", err)

    def test_huge_light_components_are_normalised(self):
        d, lp, photos = self.capture()
        bad = self.path("bad.lp")
        with open(bad, "w") as f:  # light 1 grazing at 1e300: refused, and shown as (1, 0, 0)
            f.write(f"{len(photos)}\n" + "".join(
                f"{os.path.basename(p)} {'1e300 0 0' if i == 1 else '0.2 0.1 0.9'}\n" for i, p in enumerate(photos)))
        self.refused(("fit", d, "--lp", bad, "-o", self.path("o.ptm")), photos + [bad], code=1,
                     mention="light 1 (1, 0, 0) is not above the surface")
        a, b = self.path("a.png"), self.path("b.png")
        run("relight", DOME, "--light", "1e300,0,1e300", "-o", a, check=0)
        run("relight", DOME, "--light", "1,0,1", "-o", b, check=0)
        self.assertEqual(digest(a), digest(b))

    def test_lights_below_the_surface_are_refused_everywhere(self):
        out = self.path("r.png")
        for light in ("0,0,-1", "0.5,0.5,0", "1,0"):
            self.refused(("relight", DOME, "--light", light, "-o", out), [DOME], mention="--light", absent=[out])
        self.refused(("relight", DOME, "--sweep", "4", "--elevation", "0", "-o", out), [DOME], mention="--elevation")
        d, lp, photos = self.capture()
        below = self.path("below.lp")
        write_lp(below, [(os.path.basename(p), (0.1, 0.2, -0.9 if i == 2 else 0.9)) for i, p in enumerate(photos)])
        self.refused(("fit", d, "--lp", below, "-o", self.path("o.ptm")), photos + [below], code=1,
                     mention="is not above the surface")

    def test_view_and_demo_never_write_over_an_input(self):
        # `view` and `demo` write fixed names into their --out folder: FilePlan refuses when one of
        # them is an input (here through a symlink and a hard link, and a photo of the demo's own name).
        t = self.path("t.ptm")
        shutil.copyfile(DOME, t)
        out = self.path("t-viewer")
        os.makedirs(out)
        os.symlink(t, os.path.join(out, "normals.png"))
        self.refused(("view", t, "--out", out), [t],
                     mention=["--out '" + os.path.join(out, "normals.png") + "' is the same file as the input FILE"],
                     absent=[os.path.join(out, "index.html")])
        os.remove(os.path.join(out, "normals.png"))
        os.link(t, os.path.join(out, "ptm.js"))
        self.refused(("view", t, "--out", out, "--inline"), [t], mention="is the same file as the input",
                     absent=[os.path.join(out, "index.html")])
        os.remove(os.path.join(out, "ptm.js"))
        run("view", t, "--out", out, "--quiet", check=0)  # no clash: written
        self.assertTrue(os.path.exists(os.path.join(out, "index.html")))

        d, lp, photos = self.capture()
        named = []
        for i, p in enumerate(photos):  # the demo shows capture_0.png, ... of a --capture
            q = os.path.join(d, f"capture_{i}.png")
            os.rename(p, q)
            named.append(q)
        own = os.path.join(d, "own.lp")
        write_lp(own, [(os.path.basename(q), l) for q, l in zip(named, hemisphere_lights(len(named)))])
        self.refused(("demo", "--capture", d, "--lp", own, "--out", d), named + [own],
                     mention=["--out '" + os.path.join(d, "capture_0.png") + "' is the same file as the input photo"],
                     absent=[os.path.join(d, "index.html")])
        self.refused(("demo", "--capture", d, "--lp", own, "--out", self.path("demo-x"), "--size", "96x96", "--quiet"),
                     named + [own], code=0)  # another folder: no clash

    def test_demo_quiet_is_quiet(self):
        out = self.path("demo")
        code, stdout, err = run("demo", "--quiet", "--example-size", "64", "--lights", "6", "--out", out)
        self.assertEqual(code, 0, err)
        self.assertEqual((stdout, err), ("", ""))
        self.assertTrue(os.path.exists(os.path.join(out, "index.html")))


class Test_safety_realdata(Guarded):
    """On the shared captures: a copy of rock/ fitted with lights from chrome/; real photos are never
    outputs, and a truncated one fails the fit."""

    def test_real_photos_are_never_outputs_and_a_truncated_one_fails(self):
        if not DATA or not os.path.isdir(os.path.join(DATA, "captures", "rock")):
            missing_data(self, "PTMKIT_TEST_DATA has no captures/rock: real-data safety case skipped")
        r, c = self.path("R"), self.path("C")
        shutil.copytree(os.path.join(DATA, "captures", "rock"), r)
        shutil.copytree(os.path.join(DATA, "captures", "chrome"), c)
        lp = self.path("L.lp")
        run("lights", "--sphere", c, "-o", lp, "--quiet", check=0)
        photos = sorted(os.path.join(r, f) for f in os.listdir(r))
        chrome = sorted(os.path.join(c, f) for f in os.listdir(c))
        out = self.path("rock.ptm")
        self.refused(("fit", r, "--lp", lp, "-o", os.path.join(r, "rock.0.png")), photos + [lp],
                     mention="is the same file as the input photo")
        self.refused(("fit", r, "--lp", lp, "-o", lp), photos + [lp], mention="input .lp")
        self.refused(("fit", r, "--lp", lp, "-o", out, "--error-image", os.path.join(r, "rock.5.png")),
                     photos + [lp], mention="input photo", absent=[out])
        self.refused(("lights", "--sphere", c, "-o", os.path.join(c, "chrome.3.png")), chrome,
                     mention="input photo")
        self.refused(("lights", "--sphere", c, "-o", self.path("x.lp"), "--diagnostic",
                      os.path.join(c, "chrome.mask.png")), chrome, mention="input mask")
        with open(photos[4], "rb") as f:
            data = f.read()
        with open(photos[4], "wb") as f:
            f.write(data[:5000])
        self.refused(("fit", r, "--lp", lp, "-o", out), photos + [lp], code=1, mention=photos[4], absent=[out])


class Interrupts(Guarded):
    """Writers killed at random moments: no temporary file stays, the earlier output is intact."""

    def kill_loop(self, tries, seconds):
        big = self.path("big.ptm")
        run("synth", TEXTURE, "--size", "768x768", "--block", "32", "-o", big, "--quiet", check=0)
        out = self.path("out.ptm")
        run("convert", TEXTURE, out, "--format", "rgb", check=0)  # the earlier file at the output path
        earlier = digest(out)
        # How long one write takes here: kill moments are drawn from that span.
        start = time.monotonic()
        run("convert", big, self.path("timing.ptm"), "--format", "rgb", check=0)
        span = time.monotonic() - start
        new = digest(self.path("timing.ptm"))
        os.remove(self.path("timing.ptm"))
        rng = random.Random(15)
        deadline = time.monotonic() + seconds
        outcomes = {"killed": 0, "finished": 0, "before main": 0}
        source = digest(big)
        for i in range(tries):
            if time.monotonic() > deadline:
                break
            sig = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)[i % 3]
            p = subprocess.Popen([BIN, "convert", big, out, "--format", "rgb"], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
            time.sleep(rng.uniform(0.0, span * 1.1))
            p.send_signal(sig)
            code = p.wait(timeout=60)
            # -sig: killed before main() installed the handlers (nothing written yet).
            self.assertIn(code, (0, 128 + sig, -sig), f"try {i}: signal {sig}, exit {code}")
            outcomes["finished" if code == 0 else "killed" if code > 0 else "before main"] += 1
            left = [f for f in os.listdir(self.dir) if ".tmp-" in f]
            self.assertEqual(left, [], f"try {i}: signal {int(sig)} left {left}")
            # Either the earlier file or the complete new one: never a mix, never missing.
            self.assertIn(digest(out), (earlier, new), f"try {i}")
            if digest(out) == new:
                run("convert", TEXTURE, out, "--format", "rgb", check=0)
        self.assertGreater(outcomes["killed"], 0, outcomes)
        self.assertEqual(digest(big), source)
        return outcomes


class Test_interrupt(Interrupts):
    def test_killed_writers_leave_nothing(self):
        self.kill_loop(tries=12, seconds=8)

    def test_sweep_killed_leaves_no_frame_half_written(self):
        out = self.path("f.png")
        for i, sig in enumerate((signal.SIGINT, signal.SIGTERM, signal.SIGHUP)):
            p = subprocess.Popen([BIN, "relight", TEXTURE, "--sweep", "400", "-o", out, "--quiet"])
            time.sleep(0.05 + 0.1 * i)
            p.send_signal(sig)
            self.assertIn(p.wait(timeout=60), (0, 128 + sig, -sig))
            self.assertEqual([f for f in os.listdir(self.dir) if ".tmp-" in f], [])


class Test_interrupt_long(Interrupts):
    def test_many_kills(self):
        self.kill_loop(tries=300, seconds=240)


if __name__ == "__main__":
    unittest.main()
