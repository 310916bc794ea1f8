# SPDX-License-Identifier: Apache-2.0
"""Tests of the Python module ptmkit (run by CTest with Debian's python3, numpy and cv2), on synthetic
data so they always run; test_ptmkit_data.py has those on the shared real data. With
PTMKIT_PYTHON_MODULE=cv2.ptm the same tests run against OpenCV's generated cv2.ptm (binding.py).
"""

import math
import os
import tempfile
import threading
import time
import unittest

import cv2
import numpy as np

from binding import BAD_TYPE, BAD_VALUE, NAME, error, ptmkit


HEADERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "include", "opencv2", "ptm")


def header_params():
    """{struct: [(field, C++ type, default)]} of the module's CV_EXPORTS_W_SIMPLE structs, read from the
    public headers: the CV_PROP_RW lines in order, the defaults from the constructor's initialisers
    (numbers, true/false, or a module constant such as SEAM_CUT)."""
    import re
    out = {}
    for header in sorted(os.listdir(HEADERS)):
        with open(os.path.join(HEADERS, header), encoding="utf-8") as f:
            text = f.read()
        for m in re.finditer(r"struct CV_EXPORTS_W_SIMPLE (\w+) \{(.*?)\n\};", text, re.S):
            name, body = m.group(1), m.group(2)
            init = re.search(r"CV_WRAP " + name + r"\(\)\s*:(.*?)\{\s*\}", body, re.S).group(1)
            defaults = dict(re.findall(r"(\w+)\(([^()]*)\)", init))
            fields = []
            for ctype, field in re.findall(r"CV_PROP_RW (\w+) (\w+);", body):
                text_value = defaults[field].rstrip("f")
                if text_value in ("true", "false"):
                    value = text_value == "true"
                elif re.match(r"^-?[\d.]+$", text_value):
                    value = float(text_value) if ctype in ("float", "double") else int(text_value)
                else:
                    value = getattr(ptmkit, text_value)
                fields.append((field, ctype, value))
            out[name] = fields
    return out


def synthetic_coeffs(h, w, channels=9, seed=1):
    """A smooth PTM (HxWx9 LRGB or HxWx18 RGB float32) that relights into [0, 1] for upper lights."""
    rng = np.random.default_rng(seed)
    phase, freq = rng.uniform(0, 6.28), rng.uniform(0.05, 0.15)
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    nx = 0.5 * np.cos(freq * x + phase) * np.cos(freq * y)
    ny = -0.5 * np.sin(freq * x + phase) * np.sin(freq * y)
    a = [np.full_like(x, -0.15), np.full_like(x, -0.12), 0.05 * nx, 0.6 * nx, 0.6 * ny, np.full_like(x, 0.55)]
    bgr = [0.3 + 0.2 * np.sin(0.11 * x), 0.5 + 0.1 * np.cos(0.07 * y), 0.6 + 0.2 * np.sin(0.05 * (x + y))]
    if channels == 9:
        planes = a + bgr
    else:
        planes = [a[i] * bgr[c] for c in range(3) for i in range(6)]
    return np.ascontiguousarray(np.stack(planes, axis=-1).astype(np.float32))


def ring_lights():
    """12 well-spread unit lights (two interleaved rings), as an (N, 3) float64 array."""
    out = []
    for i in range(12):
        elev, azim = math.radians(60 if i % 2 else 35), math.radians(30 * i + 7)
        out.append([math.cos(elev) * math.cos(azim), math.cos(elev) * math.sin(azim), math.sin(elev)])
    return np.array(out)


def chrome_sphere(size, centre, radius, light):
    """A mirror ball seen orthographically, with the highlight of `light` (8-bit BGR)."""
    h = np.asarray(light, np.float64) + (0, 0, 1)
    h /= np.linalg.norm(h)
    sx, sy = centre[0] + radius * h[0], centre[1] - radius * h[1]
    y, x = np.mgrid[0:size[1], 0:size[0]].astype(np.float64)
    inside = (x - centre[0]) ** 2 + (y - centre[1]) ** 2 <= radius**2
    v = np.minimum(40 + 215 * np.exp(-((x - sx) ** 2 + (y - sy) ** 2) / 4), 255).astype(np.uint8)
    img = np.where(inside, v, 0).astype(np.uint8)
    return cv2.merge([img, img, img]), (inside * 255).astype(np.uint8)


class Api(unittest.TestCase):
    """The names, defaults and conventions of cv2.ptm as OpenCV's generator would write them."""

    def test_enum_constants(self):
        expected = dict(PTM_LRGB=0, PTM_RGB=1, PTM_FILE_AUTO=0, PTM_FILE_LRGB=1, PTM_FILE_RGB=2, PTM_FILE_JPEG_LRGB=3,
                        RELIGHT_DEFAULT=0, RELIGHT_DIFFUSE_GAIN=1, RELIGHT_SPECULAR=2, RELIGHT_NORMALS=3,
                        SEAM_CUT=0, SEAM_BLEND=1, SEARCH_FAST=0, SEARCH_BRUTE=1, FEATURE_ORTHONORMAL=0,
                        FEATURE_RAW=1, FEATURE_APPEARANCE=2, BASIS_LEGENDRE=0, BASIS_DISK=1)
        for name, value in expected.items():
            self.assertEqual(getattr(ptmkit, name), value, name)

    def test_params_follow_the_header(self):
        """Every parameter struct has exactly the header's CV_PROP_RW fields, with their types and the
        constructor's defaults: read from opencv2/ptm/*.hpp, so Python cannot drift from C++."""
        structs = header_params()
        self.assertEqual(sorted(structs), ["FitParams", "RelightParams", "SynthesisParams"])
        self.assertEqual(len(structs["SynthesisParams"]), 16)
        for cls, fields in structs.items():
            instance = getattr(ptmkit, cls)()
            public = [n for n in dir(instance) if not n.startswith("_")]
            self.assertEqual(sorted(public), sorted(name for name, _, _ in fields), cls)
            for name, ctype, default in fields:
                value = getattr(instance, name)
                self.assertIs(type(value), {"int": int, "float": float, "double": float, "bool": bool}[ctype],
                              "%s.%s" % (cls, name))
                expected = np.float32(default) if ctype == "float" else default
                self.assertEqual(value, expected, "%s.%s: default" % (cls, name))

    def test_params_fields_are_writable(self):
        r = ptmkit.RelightParams()
        r.gain = 5
        self.assertEqual(r.gain, 5.0)
        s = ptmkit.SynthesisParams()
        s.seed = -123456789
        self.assertEqual(s.seed, -123456789)
        with self.assertRaises(BAD_TYPE):
            s.seed = 2**40  # an int in C++: OpenCV 4.6's converters have no wider integer property
        f = ptmkit.FitParams()
        f.imageWidth = 200
        self.assertEqual(type(f.imageWidth), float)

    def test_docstrings_are_gen2_prototypes(self):
        self.assertIn("relight(coeffs, light[, dst[, mode[, ddepth[, params]]]]) -> dst", ptmkit.relight.__doc__)
        self.assertIn("synthesizePTM(example, size[, result[, params[, map]]]) -> result, map",
                      ptmkit.synthesizePTM.__doc__)
        self.assertIn("fitPTM(images, lightDirs[, coeffs[, format[, params]]]) -> coeffs", ptmkit.fitPTM.__doc__)
        self.assertIn("readLightPositions(path[, lightDirs]) -> imageFiles, lightDirs",
                      ptmkit.readLightPositions.__doc__)

    def test_output_array_as_optional_argument(self):
        coeffs = synthetic_coeffs(10, 12)
        dst = np.zeros((10, 12, 3), np.uint8)
        # cv2 order: the output array is the first optional argument, before mode.
        out = ptmkit.relight(coeffs, (0.2, 0.1, 1), dst, ptmkit.RELIGHT_DEFAULT, cv2.CV_8U)
        self.assertIs(out, dst)
        np.testing.assert_array_equal(dst, ptmkit.relight(coeffs, (0.2, 0.1, 1)))
        # An array the result does not fit in is replaced, as in cv2.
        small = np.zeros((2, 2, 3), np.uint8)
        self.assertEqual(ptmkit.relight(coeffs, (0, 0, 1), small).shape, (10, 12, 3))


class Relight(unittest.TestCase):
    def test_types_and_light_forms(self):
        coeffs = synthetic_coeffs(23, 37)
        img = ptmkit.relight(coeffs, (0.3, 0.2, 0.9))
        self.assertEqual((img.shape, img.dtype), ((23, 37, 3), np.uint8))
        forms = [np.array([0.3, 0.2, 0.9]), np.array([[0.3], [0.2], [0.9]], np.float32)]
        if NAME == "ptmkit":
            forms.append([0.3, 0.2, 0.9])  # a list too (OpenCV 4.6's cv2 takes tuples and arrays only)
        for light in forms:
            np.testing.assert_array_equal(ptmkit.relight(coeffs, light), img)
        f = ptmkit.relight(coeffs, (0.3, 0.2, 0.9), ddepth=cv2.CV_32F)
        self.assertEqual(f.dtype, np.float32)
        self.assertLessEqual(np.abs(np.round(f * 255) - img).max(), 1)
        rgb = ptmkit.relight(synthetic_coeffs(23, 37, 18), (0.3, 0.2, 0.9), mode=ptmkit.RELIGHT_SPECULAR)
        self.assertEqual(rgb.shape, (23, 37, 3))

    def test_params_reach_the_renderer(self):
        coeffs = synthetic_coeffs(16, 16)
        p = ptmkit.RelightParams()
        a = ptmkit.relight(coeffs, (0.3, 0.2, 0.9), mode=ptmkit.RELIGHT_DIFFUSE_GAIN, params=p)
        p.gain = 8
        b = ptmkit.relight(coeffs, (0.3, 0.2, 0.9), mode=ptmkit.RELIGHT_DIFFUSE_GAIN, params=p)
        self.assertGreater(np.abs(a.astype(int) - b).max(), 0)

    def test_views_of_larger_arrays(self):
        big = synthetic_coeffs(60, 80, 9, seed=3)
        for view in (big[5:40, 7:70],           # an ROI: rows at the big array's stride, no copy
                     big[::2, ::3],             # every other row / third column: not a Mat layout
                     big[::-1, :],              # negative row stride
                     np.asfortranarray(big)):   # column-major
            self.assertFalse(view.flags.c_contiguous and view is not big)
            np.testing.assert_array_equal(ptmkit.relight(view, (0.1, -0.2, 1)),
                                          ptmkit.relight(np.ascontiguousarray(view), (0.1, -0.2, 1)))
        normals = ptmkit.computeNormals(big[::2, ::2])
        np.testing.assert_array_equal(normals, ptmkit.computeNormals(np.ascontiguousarray(big[::2, ::2])))

    def test_normals(self):
        n = ptmkit.computeNormals(synthetic_coeffs(19, 29))
        self.assertEqual((n.shape, n.dtype), ((19, 29, 3), np.float32))
        np.testing.assert_allclose(np.linalg.norm(n, axis=2), 1, atol=1e-5)
        self.assertGreaterEqual(n[:, :, 2].min(), 0)

    def test_relighter_equals_relight(self):
        for channels in (9, 18):
            coeffs = synthetic_coeffs(31, 45, channels, seed=channels)[3:, 2:40]  # a view
            relighter = ptmkit.createRelighter(coeffs)
            self.assertFalse(relighter.empty())
            self.assertEqual(relighter.getDefaultName(), "PTM.Relighter")
            p = ptmkit.RelightParams()
            p.exponent = 20
            for mode in (ptmkit.RELIGHT_DEFAULT, ptmkit.RELIGHT_DIFFUSE_GAIN, ptmkit.RELIGHT_SPECULAR,
                         ptmkit.RELIGHT_NORMALS):
                for ddepth in (cv2.CV_8U, cv2.CV_32F):
                    for light in ((0, 0, 1), (0.5, -0.3, 0.8), (0.3, 0.2, -0.5)):
                        np.testing.assert_array_equal(
                            relighter.relight(light, mode=mode, ddepth=ddepth, params=p),
                            ptmkit.relight(coeffs, light, None, mode, ddepth, p))

    def test_relighter_from_threads(self):
        coeffs = synthetic_coeffs(120, 160)
        relighter = ptmkit.createRelighter(coeffs)
        lights = [(0.1 * i, -0.05 * i, 1) for i in range(8)]
        expected = [ptmkit.relight(coeffs, l) for l in lights]
        results = {}

        def work(i):
            results[i] = [relighter.relight(l) for l in lights for _ in range(3)]

        threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for i in range(4):
            for k, img in enumerate(results[i]):
                np.testing.assert_array_equal(img, expected[k // 3])


class Gil(unittest.TestCase):
    def test_released_while_the_core_works(self):
        """A Python thread keeps running while another waits in ptmkit (a held GIL would stall it)."""
        example = synthetic_coeffs(64, 64, 9, seed=2)
        p = ptmkit.SynthesisParams()
        p.blockSize, p.search = 16, ptmkit.SEARCH_BRUTE
        size = 128
        while True:  # a call long enough to tell a stall from scheduling noise
            t0 = time.perf_counter()
            ptmkit.synthesizePTM(example, (size, size), params=p)
            duration = time.perf_counter() - t0
            if duration > 0.15 or size >= 1024:
                break
            size *= 2
        worker = threading.Thread(target=ptmkit.synthesizePTM, args=(example, (size, size)), kwargs={"params": p})
        longest_gap, last = 0.0, time.perf_counter()
        start = last
        worker.start()
        while worker.is_alive():
            now = time.perf_counter()
            longest_gap, last = max(longest_gap, now - last), now
        worker.join()
        # Judged against this call's own duration: a held GIL stalls the main thread for all of it,
        # while a loaded machine stretches the call and the scheduling gaps alike.
        call = time.perf_counter() - start
        self.assertGreater(call, duration / 4)
        self.assertLess(longest_gap, call / 2, "main thread stalled %.3f s of a %.3f s call" % (longest_gap, call))


class Errors(unittest.TestCase):
    def assertPtmError(self, fn, needle):
        with self.assertRaises(error) as ctx:
            fn()
        self.assertIn(needle, str(ctx.exception))
        self.assertIn(needle, ctx.exception.msg)
        self.assertIsInstance(ctx.exception.code, int)

    def test_wrong_dtypes(self):
        c = synthetic_coeffs(8, 8)
        self.assertPtmError(lambda: ptmkit.relight(c.astype(np.float64), (0, 0, 1)), "CV_32F")
        self.assertPtmError(lambda: ptmkit.relight(c.astype(np.uint16), (0, 0, 1)), "CV_32F")
        with self.assertRaises(BAD_TYPE):
            ptmkit.relight(c.astype(np.int64), (0, 0, 1))
        with self.assertRaises(BAD_TYPE):
            ptmkit.relight(c.astype(np.complex64), (0, 0, 1))
        with self.assertRaises(BAD_TYPE):
            ptmkit.relight([[1.0, 2.0]], (0, 0, 1))
        images = [np.zeros((8, 8, 3), np.float64) for _ in range(6)]
        self.assertPtmError(lambda: ptmkit.fitPTM(images, ring_lights()[:6]), "depth")
        self.assertPtmError(lambda: ptmkit.relight(c, (0, 0, 1), ddepth=cv2.CV_16U), "ddepth")

    def test_wrong_shapes(self):
        c = synthetic_coeffs(8, 8)
        self.assertPtmError(lambda: ptmkit.relight(c[:, :, :6], (0, 0, 1)), "channels")
        self.assertPtmError(lambda: ptmkit.relight(c[:, :, 0], (0, 0, 1)), "channels")
        self.assertPtmError(lambda: ptmkit.relight(np.zeros((0, 4, 9), np.float32), (0, 0, 1)), "empty")
        with self.assertRaises(BAD_VALUE):
            ptmkit.relight(np.zeros((2, 2, 2, 9), np.float32), (0, 0, 1))
        with self.assertRaises(BAD_VALUE):
            ptmkit.relight(c, (0, 1))
        self.assertPtmError(lambda: ptmkit.relight(c, (0, 0, 0)), "light")
        self.assertPtmError(lambda: ptmkit.relight(c, (0, 0, 1), mode=9), "mode")
        self.assertPtmError(lambda: ptmkit.createRelighter(c[:, :, :4]), "channels")
        self.assertPtmError(lambda: ptmkit.createRelighter(c).relight((0, 0, 1), mode=9), "mode")
        images = [np.zeros((8, 8), np.uint8)] * 5
        self.assertPtmError(lambda: ptmkit.fitPTM(images, ring_lights()[:5]), "6")
        images = [np.zeros((8, 8), np.uint8)] * 5 + [np.zeros((8, 9), np.uint8)]
        self.assertPtmError(lambda: ptmkit.fitPTM(images, ring_lights()[:6]), "images[5]")
        self.assertPtmError(lambda: ptmkit.fitPTM([np.zeros((8, 8), np.uint8)] * 6, np.zeros((6, 2))), "N×3")
        stack = np.zeros((6, 8, 8), np.uint8)
        if NAME == "ptmkit":
            with self.assertRaises(TypeError):
                ptmkit.fitPTM(stack, ring_lights()[:6])  # a stack, not a sequence
        else:  # cv2's converter reads an array as the sequence along its first axis
            np.testing.assert_array_equal(ptmkit.fitPTM(stack, ring_lights()[:6]),
                                          ptmkit.fitPTM(list(stack), ring_lights()[:6]))
        self.assertPtmError(lambda: ptmkit.synthesizePTM(c, (0, 10)), "size")
        with self.assertRaises(BAD_VALUE):
            ptmkit.synthesizePTM(c, (10, 10, 3))
        with self.assertRaises(BAD_TYPE):
            ptmkit.synthesizePTM(c, (10.5, 10))
        with self.assertRaises(BAD_TYPE):
            ptmkit.relight(c, (0, 0, 1), params=ptmkit.SynthesisParams())
        if NAME == "ptmkit":  # OpenCV 4.6's cv2 does not check that an output array is writable
            read_only = np.zeros((8, 8, 3), np.uint8)
            read_only.setflags(write=False)
            with self.assertRaises(TypeError):
                ptmkit.relight(c, (0, 0, 1), read_only)  # an output array must be writable

    def test_missing_files(self):
        self.assertPtmError(lambda: ptmkit.readPTM("/nonexistent/tablet.ptm"), "/nonexistent/tablet.ptm")
        self.assertPtmError(lambda: ptmkit.readLightPositions("/nonexistent/lights.lp"), "/nonexistent/lights.lp")
        self.assertPtmError(lambda: ptmkit.writePTM("/nonexistent/dir/out.ptm", synthetic_coeffs(4, 4)),
                            "/nonexistent/dir/out.ptm")


class FitAndFiles(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="ptmkit-py-")
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_imread_fit_imwrite(self):
        """cv2.imread -> ptmkit.fitPTM -> ptmkit.relight -> cv2.imwrite, with the images as views."""
        truth = synthetic_coeffs(40, 50)
        lights = ring_lights()
        names = []
        for i, l in enumerate(lights):
            names.append(os.path.join(self.dir, "cap.%d.png" % i))
            self.assertTrue(cv2.imwrite(names[-1], ptmkit.relight(truth, l)))
        images = [cv2.imread(n) for n in names]
        coeffs = ptmkit.fitPTM(images, lights)
        self.assertEqual((coeffs.shape, coeffs.dtype), ((40, 50, 9), np.float32))
        self.assertEqual(ptmkit.fitPTM(images, lights, format=ptmkit.PTM_RGB).shape, (40, 50, 18))
        # cv2's positional order: the output array comes before format.
        self.assertEqual(ptmkit.fitPTM(images, lights, None, ptmkit.PTM_RGB).shape, (40, 50, 18))
        # Views of larger images (an ROI, then every other pixel) fit like their copies.
        roi = [im[3:30, 4:44] for im in images]
        np.testing.assert_array_equal(ptmkit.fitPTM(roi, lights), ptmkit.fitPTM([r.copy() for r in roi], lights))
        strided = [im[::2, ::2] for im in images]
        np.testing.assert_array_equal(ptmkit.fitPTM(strided, lights),
                                      ptmkit.fitPTM([s.copy() for s in strided], lights))
        # The fit reproduces its inputs, and the relit image survives imwrite/imread.
        for i in (0, 5, 11):
            relit = ptmkit.relight(coeffs, lights[i])
            self.assertLessEqual(np.abs(relit.astype(int) - images[i]).max(), 3)
        out = os.path.join(self.dir, "relit.png")
        self.assertTrue(cv2.imwrite(out, ptmkit.relight(coeffs, (0.2, 0.3, 0.9))))
        np.testing.assert_array_equal(cv2.imread(out), ptmkit.relight(coeffs, (0.2, 0.3, 0.9)))
        # 16-bit and gray captures are accepted as cv2 reads them.
        gray16 = [(cv2.cvtColor(im, cv2.COLOR_BGR2GRAY).astype(np.uint16) * 257) for im in images]
        self.assertEqual(ptmkit.fitPTM(gray16, lights.astype(np.float32)).shape, (40, 50, 9))

    def test_write_read_round_trip(self):
        for channels, fmt in ((9, ptmkit.PTM_FILE_AUTO), (18, ptmkit.PTM_FILE_RGB), (9, ptmkit.PTM_FILE_JPEG_LRGB)):
            coeffs = synthetic_coeffs(20, 32, channels)  # JPEG PTMs need widths of multiples of 4
            path = os.path.join(self.dir, "t%d_%d.ptm" % (channels, fmt))
            self.assertIsNone(ptmkit.writePTM(path, coeffs[::-1, :], fmt, 90))
            back = ptmkit.readPTM(path)
            self.assertEqual((back.shape, back.dtype), (coeffs.shape, np.float32))
            diff = np.abs(ptmkit.relight(back, (0.2, 0.1, 1)).astype(int) - ptmkit.relight(coeffs[::-1], (0.2, 0.1, 1)))
            self.assertLessEqual(diff.max(), 6 if fmt == ptmkit.PTM_FILE_JPEG_LRGB else 2)
        self.assertPtmError = Errors.assertPtmError.__get__(self)
        self.assertPtmError(lambda: ptmkit.writePTM(os.path.join(self.dir, "x.ptm"), synthetic_coeffs(4, 4, 18),
                                                    ptmkit.PTM_FILE_LRGB), "")
        self.assertFalse(os.path.exists(os.path.join(self.dir, "x.ptm")))

    def test_read_light_positions(self):
        for i in range(3):
            cv2.imwrite(os.path.join(self.dir, "p%d.png" % i), np.zeros((4, 4), np.uint8))
        lp = os.path.join(self.dir, "lights.lp")
        with open(lp, "w") as f:
            f.write("3\np0.png 0 0 2\np1.png 1 0 1\nC:\\shots\\p2.png 0,0 -1 1\n")
        files, lights = ptmkit.readLightPositions(lp)
        self.assertEqual([os.path.basename(p) for p in files], ["p0.png", "p1.png", "p2.png"])
        self.assertEqual((lights.shape, lights.dtype), ((3, 3), np.float32))
        np.testing.assert_allclose(lights[1], [math.sqrt(0.5), 0, math.sqrt(0.5)], atol=1e-6)

    def test_estimate_lights_from_sphere(self):
        lights = ring_lights()
        spheres, mask = [], None
        for l in lights:
            img, mask = chrome_sphere((120, 110), (60.0, 52.0), 40.0, l)
            spheres.append(img)
        est = ptmkit.estimateLightsFromSphere(spheres, mask)
        self.assertEqual((est.shape, est.dtype), ((12, 3), np.float32))
        angles = np.degrees(np.arccos(np.clip(np.sum(est * lights, axis=1), -1, 1)))
        self.assertLess(angles.max(), 4.0)
        self.assertPtmError = Errors.assertPtmError.__get__(self)
        self.assertPtmError(lambda: ptmkit.estimateLightsFromSphere([np.zeros_like(spheres[0])], mask), "")


def dome_capture(width_mm=200.0, w=48, h=36, radius=1.5):
    """A flat matte plane (BGR albedo 0.6, 0.8, 1.0) under 30 lamps on a dome of `radius` image widths:
    every pixel sees its own direction and the 1/d² falloff (radius 0: distant lamps). Returns the
    8-bit BGR photos, the lamp positions in mm (origin at the image centre, z up) and the directions
    from the centre."""
    rng = np.random.default_rng(4)
    dirs = []
    while len(dirs) < 30:
        v = rng.normal(size=3)
        v /= np.linalg.norm(v)
        if v[2] > 0.35:
            dirs.append(v)
    dirs = np.array(dirs)
    pos = dirs * radius * width_mm
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    u, v = (x + 0.5 - w / 2) / w * width_mm, (h / 2 - y - 0.5) / w * width_mm
    d0sq = (radius * width_mm) ** 2
    photos = []
    for p, l in zip(pos, dirs):
        dx, dy, dz = p[0] - u, p[1] - v, p[2]
        d2 = dx * dx + dy * dy + dz * dz
        shade = 0.6 * dz / np.sqrt(d2) * d0sq / d2 if radius > 0 else np.full_like(u, 0.6 * l[2])
        photos.append(np.clip(np.round(np.stack([shade * 0.6, shade * 0.8, shade], -1) * 255), 0, 255).astype(np.uint8))
    return photos, pos, dirs


class NearLights(unittest.TestCase):
    def test_positions_flatten_the_spotlight(self):
        photos, pos, dirs = dome_capture()
        params = ptmkit.FitParams()
        params.imageWidth = 200.0
        distant_photos, _, _ = dome_capture(radius=0)
        # Relit from above, the plane is uniform (0.6 · albedo): RMS error in 8-bit levels.
        flat = np.array([0.6 * 0.6, 0.6 * 0.8, 0.6]) * 255
        err = lambda c: np.sqrt(np.mean((ptmkit.relight(c, (0, 0, 1), None, ptmkit.RELIGHT_DEFAULT, cv2.CV_32F) * 255
                                         - flat) ** 2))
        for fmt in (ptmkit.PTM_RGB, ptmkit.PTM_LRGB):
            directional = ptmkit.fitPTM(photos, dirs, format=fmt)
            near = ptmkit.fitPTM(photos, pos, None, fmt, params)
            distant = ptmkit.fitPTM(distant_photos, dirs, format=fmt)
            self.assertEqual(near.shape, directional.shape)
            # With the positions as good as the same plane under distant lamps (the biquadratic's
            # own error on a Lambertian plane); with the directions from the centre, the spotlight.
            self.assertLess(err(near), err(distant) + 0.5, fmt)
            self.assertGreater(err(directional), 2 * err(distant), fmt)
        # Keywords as in cv2; positions as float32 give the same fit.
        np.testing.assert_allclose(ptmkit.fitPTM(photos, pos.astype(np.float32), params=params),
                                   ptmkit.fitPTM(photos, pos, params=params), atol=1e-4)

    def test_bad_geometry_names_the_light(self):
        photos, pos, _ = dome_capture(w=16, h=12)
        params = ptmkit.FitParams()
        params.imageWidth = 200.0
        low = pos.copy()
        low[4, 2] = -10
        with self.assertRaises(error) as ctx:
            ptmkit.fitPTM(photos, low, params=params)
        self.assertIn("light 4", str(ctx.exception))
        params.imageWidth = -1
        with self.assertRaises(error) as ctx:
            ptmkit.fitPTM(photos, pos, params=params)
        self.assertIn("imageWidth", str(ctx.exception))


class Synthesis(unittest.TestCase):
    def test_result_and_map(self):
        example = synthetic_coeffs(64, 64, 9, seed=4)
        p = ptmkit.SynthesisParams()
        p.blockSize, p.seed = 16, 5
        result, source = ptmkit.synthesizePTM(example, (90, 70), params=p)
        self.assertEqual((result.shape, result.dtype), ((70, 90, 9), np.float32))
        self.assertEqual((source.shape, source.dtype), ((70, 90, 2), np.float32))
        # Same seed, same output; the map sends every pixel to one that relights alike.
        again, _ = ptmkit.synthesizePTM(example, (90, 70), None, p)
        np.testing.assert_array_equal(again, result)
        copied = ptmkit.applySynthesisMap(source, example)
        self.assertEqual(copied.shape, result.shape)
        diff = np.abs(ptmkit.relight(copied, (0.2, 0.3, 0.9)).astype(int) - ptmkit.relight(result, (0.2, 0.3, 0.9)))
        self.assertLessEqual(diff.max(), 1)
        normals = ptmkit.applySynthesisMap(source, ptmkit.computeNormals(example))
        self.assertEqual(normals.shape, (70, 90, 3))
        self.assertEqual(ptmkit.applySynthesisMap(source, np.zeros((64, 64), np.uint16)).dtype, np.uint16)


if __name__ == "__main__":
    unittest.main()
