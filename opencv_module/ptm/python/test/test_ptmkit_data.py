# SPDX-License-Identifier: Apache-2.0
"""Tests of the Python module ptmkit (or cv2.ptm: binding.py) on the shared real data ($PTMKIT_TEST_DATA).
Without it the script says so and exits with 77, which CTest reports as a skipped test.
"""

import os
import sys
import unittest

import cv2
import numpy as np

from binding import ptmkit

DATA = os.environ.get("PTMKIT_TEST_DATA") or os.environ.get("PTMKIT_TEST_DATA_FALLBACK", "")
# CI sets it: missing data fails the suite instead of skipping it.
REQUIRE_DATA = os.environ.get("PTMKIT_REQUIRE_DATA") == "1"


class RealData(unittest.TestCase):
    root = DATA

    def missing(self, message):
        if REQUIRE_DATA:
            self.fail(message + " (PTMKIT_REQUIRE_DATA=1)")
        self.skipTest(message)

    def test_tablet_relights(self):
        path = os.path.join(self.root, "ptm", "tablet1.ptm")
        if not os.path.exists(path):
            self.missing("ptm/tablet1.ptm not in PTMKIT_TEST_DATA")
        coeffs = ptmkit.readPTM(path)
        img = ptmkit.relight(coeffs, (0.4, 0.5, 0.77))
        self.assertEqual(img.shape, coeffs.shape[:2] + (3,))
        self.assertGreater(img[:, :, 1].std(), 10)
        np.testing.assert_array_equal(ptmkit.createRelighter(coeffs).relight((0.4, 0.5, 0.77)), img)

    def test_capture_with_chrome_sphere(self):
        folder = os.path.join(self.root, "captures")
        if not os.path.isdir(os.path.join(folder, "chrome")):
            self.missing("captures/chrome not in PTMKIT_TEST_DATA")
        chrome = [cv2.imread(os.path.join(folder, "chrome", "chrome.%d.png" % i)) for i in range(12)]
        mask = cv2.imread(os.path.join(folder, "chrome", "chrome.mask.png"), cv2.IMREAD_GRAYSCALE)
        lights = ptmkit.estimateLightsFromSphere(chrome, mask)
        name = "rock" if os.path.isdir(os.path.join(folder, "rock")) else "gray"
        images = [cv2.imread(os.path.join(folder, name, "%s.%d.png" % (name, i))) for i in range(12)]
        coeffs = ptmkit.fitPTM(images, lights)
        self.assertEqual(coeffs.shape[:2], images[0].shape[:2])
        relit = ptmkit.relight(coeffs, lights[3])
        self.assertLess(np.abs(relit.astype(int) - images[3]).mean(), 12)


if __name__ == "__main__":
    if not DATA or not os.path.isdir(DATA):
        print("real test data not found: set PTMKIT_TEST_DATA to the shared data folder (e.g. ../shared/data)")
        sys.exit(1 if REQUIRE_DATA else 77)
    unittest.main(verbosity=2)
