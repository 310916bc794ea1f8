# SPDX-License-Identifier: Apache-2.0
"""The second Python route: OpenImageIO's own binding (python3-openimageio) reads a PTM through ptmkit's
plugin (OIIO_LIBRARY_PATH), relit on read, and gets the pixels ptmkit.relight gives (RGB vs BGR).
Exits with 77 (CTest: skipped) when this interpreter has no OpenImageIO module.
"""

import os
import sys
import tempfile
import unittest

import numpy as np

import ptmkit

try:
    import OpenImageIO as oiio
except ImportError:
    oiio = None

sys.path.insert(0, os.path.dirname(__file__))
from test_ptmkit import synthetic_coeffs  # noqa: E402


class OiioRoute(unittest.TestCase):
    def test_relit_on_read_equals_ptmkit(self):
        with tempfile.TemporaryDirectory(prefix="ptmkit-oiio-") as tmp:
            for channels in (9, 18):
                path = os.path.join(tmp, "t%d.ptm" % channels)
                ptmkit.writePTM(path, synthetic_coeffs(24, 32, channels))
                config = oiio.ImageSpec()
                config.attribute("ptm:light", "float[3]", (0.4, 0.5, 0.77))
                buf = oiio.ImageBuf(path, 0, 0, config)
                rgb = buf.get_pixels(oiio.UINT8)
                self.assertIsNotNone(rgb, oiio.geterror())
                self.assertEqual(rgb.shape, (24, 32, 3))
                bgr = ptmkit.relight(ptmkit.readPTM(path), (0.4, 0.5, 0.77))
                np.testing.assert_array_equal(rgb[:, :, ::-1], bgr)


if __name__ == "__main__":
    if oiio is None:
        print("no OpenImageIO module in %s (python3-openimageio): skipped" % sys.executable)
        sys.exit(77)
    unittest.main(verbosity=2)
