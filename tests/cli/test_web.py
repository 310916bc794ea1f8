#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""End-to-end tests of the web RTI commands (ptmkit publish; info/relight/convert/normals/synth on
web RTI folders). Run by CTest like test_cli.py, whose helpers it uses."""
import json
import os
import re
import unittest

from test_cli import DOME, DOME_RGB, RealData, Tmp, needs_data, read_png, run


def pixels(path):
    w, h, c, _, rows = read_png(path)
    return w, h, [v for row in rows for v in row]


def published(folder):
    """The files of a publication; a tool built with the viewer adds its page, index.html."""
    files = sorted(os.listdir(folder))
    if HAS_VIEWER:
        assert "index.html" in files, folder + " has no index.html"
        files.remove("index.html")
    return files


HAS_VIEWER = re.search(r"^\s+view\b", run("--help", check=0)[1], re.M) is not None


def mean_abs_diff(a, b):
    self_w, self_h, pa = pixels(a)
    _, _, pb = pixels(b)
    return sum(abs(x - y) for x, y in zip(pa, pb)) / len(pa)


class Test_web(Tmp):
    def test_publish_every_layout_and_read_back(self):
        ref = self.path("ref.png")
        run("relight", DOME, "--light", "0.3,0.2", "-o", ref, check=0)
        for layout in ("image", "deepzoom", "tarzoom", "itarzoom"):
            out = self.path("pub_" + layout)
            args = ["publish", DOME, "-o", out, "--layout", layout]
            if layout != "image":
                args += ["--tile-size", "16"]
            run(*args, check=0)
            info = json.loads(run("info", out, "--json", check=0)[1])
            self.assertEqual((info["layout"], info["width"], info["height"]), (layout, 20, 16))
            self.assertEqual((info["type"], info["colorspace"], info["nplanes"]), ("ptm", "lrgb", 9))
            self.assertEqual(info["stores"], "a PTM")
            relit = self.path(layout + ".png")
            run("relight", os.path.join(out, "info.json"), "--light", "0.3,0.2", "-o", relit, check=0)
            self.assertLess(mean_abs_diff(ref, relit), 2.0, layout)
        self.assertEqual(published(self.path("pub_itarzoom")), ["info.json", "planes.tzb", "planes.tzi"])

    def test_rgb_ptm_converts_back_exactly_shaped(self):
        out = self.path("rgb")
        run("publish", DOME_RGB, "-o", out, "--quality", "90", "--normals", check=0)
        self.assertTrue(os.path.exists(os.path.join(out, "normals.jpg")))
        info = json.loads(run("info", out, "--json", check=0)[1])
        self.assertEqual((info["colorspace"], info["nplanes"], info["quality"]), ("rgb", 18, 90))
        back = self.path("back.ptm")
        _, _, err = run("convert", out, back, check=0)
        self.assertNotIn("refit", err)  # a ptm folder is a PTM: no fit
        self.assertEqual(json.loads(run("info", back, "--json", check=0)[1])["kind"], "RGB")
        run("normals", out, "-o", self.path("n.png"), check=0)
        run("relight", out, "--light", "0.1,0.1", "--mode", "specular", "-o", self.path("s.png"), check=0)

    def test_refuses_foreign_folders_and_replaces_publications(self):
        folder = self.path("photos")
        os.mkdir(folder)
        with open(os.path.join(folder, "keep.txt"), "w") as f:
            f.write("precious")
        self.assertFails("publish", DOME, "-o", folder, mention="refusing")
        with open(os.path.join(folder, "keep.txt")) as f:
            self.assertEqual(f.read(), "precious")
        out = self.path("pub")
        run("publish", DOME, "-o", out, "--layout", "tarzoom", "--tile-size", "16", check=0)
        run("publish", DOME, "-o", out, check=0)
        self.assertEqual(published(out), ["info.json", "plane_0.jpg", "plane_1.jpg", "plane_2.jpg"])
        self.assertEqual(sorted(n for n in os.listdir(self.dir) if n.startswith(".")), [])

    def test_usage(self):
        self.assertUsage("publish", DOME, "-o", self.path("x"), "--layout", "zip", mention="--layout")
        self.assertUsage("publish", DOME, "-o", self.path("x"), "--tile-size", "64", mention="--tile-size")
        self.assertUsage("publish", DOME, "-o", self.path("x"), "--quality", "0", mention="--quality")
        self.assertUsage("publish", DOME, mention="--out")

    def test_bad_folder(self):
        out = self.path("pub")
        run("publish", DOME, "-o", out, check=0)
        os.remove(os.path.join(out, "plane_2.jpg"))
        self.assertFails("info", out, mention="plane_2.jpg")
        with open(os.path.join(out, "info.json"), "w") as f:
            f.write('{"width": 1e9}')
        self.assertFails("relight", out, "--light", "0,0", "-o", self.path("r.png"), mention="width")


@needs_data
class Test_web_realdata(RealData):
    def test_relight_real_folders(self):
        for name in ("coin_ptm", "coin_hsh"):
            d = self.data("web/" + name)
            info = json.loads(run("info", d, "--json", check=0)[1])
            self.assertEqual((info["width"], info["height"], info["layout"]), (512, 512, "image"))
            a, b = self.path(name + "_a.png"), self.path(name + "_b.png")
            run("relight", d, "--light", "-0.3,0.4", "-o", a, check=0)
            run("relight", os.path.join(d, "info.json"), "--light", "-0.3,0.4", "-o", b, check=0)
            self.assertEqual(pixels(a), pixels(b))
            run("normals", d, "-o", self.path(name + "_n.png"), check=0)

    def test_hsh_folder_convert_synth_publish(self):
        d = self.data("web/coin_hsh")
        _, _, err = run("convert", d, self.path("c.ptm"), "--lights", "16", check=0)
        self.assertIn("least-squares refit: RMS error", err)
        run("convert", d, self.path("c.rti"), "--lights", "16", check=0)
        run("synth", d, "--size", "64x64", "--block", "32", "--overlap", "8", "-o", self.path("s.rti"), "--quiet",
            check=0)
        out = self.path("relaid")
        run("publish", d, "-o", out, "--layout", "deepzoom", check=0)
        a, b = self.path("a.png"), self.path("b.png")
        run("relight", d, "--light", "0.2,0.3", "-o", a, check=0)
        run("relight", out, "--light", "0.2,0.3", "-o", b, check=0)
        self.assertLess(mean_abs_diff(a, b), 1.5)

    def test_publish_real_rti(self):
        vase = self.data("rti/vase.rti")
        out = self.path("vase")
        run("publish", vase, "-o", out, "--layout", "itarzoom", check=0)
        info = json.loads(run("info", out, "--json", check=0)[1])
        self.assertEqual((info["type"], info["nplanes"], info["width"]), ("hsh", 27, 320))
        a, b = self.path("a.png"), self.path("b.png")
        run("relight", vase, "--light", "0.2,0.3", "-o", a, check=0)
        run("relight", out, "--light", "0.2,0.3", "-o", b, check=0)
        self.assertLess(mean_abs_diff(a, b), 1.5)


if __name__ == "__main__":
    unittest.main()
