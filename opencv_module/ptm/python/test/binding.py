# SPDX-License-Identifier: Apache-2.0
"""The Python binding of cv::ptm the tests run against, chosen by PTMKIT_PYTHON_MODULE:

- "ptmkit" (the default): the standalone module of this folder (pybind11, ptmkit_module.cpp);
- "cv2.ptm": the module OpenCV's own generator makes when cv::ptm is built inside OpenCV
  (scripts/opencv-contrib-check).

Both must pass the same tests: same functions, arguments, defaults and results. They differ only in
what their converters raise for arguments that are not arrays/numbers of the right kind (cv2's
overloaded wrappers report every conversion failure as cv2.error; OpenCV 4.6's cv2 takes no list for
a light, reads a 3-D array as a sequence of images, does not check that an output array is writable)
and in the exception class.
"""

import os

import cv2

NAME = os.environ.get("PTMKIT_PYTHON_MODULE", "ptmkit")

if NAME == "ptmkit":
    import ptmkit

    error = ptmkit.error
    BAD_TYPE = TypeError    # a dtype OpenCV has no depth for, a list for an array, a float for an int
    BAD_VALUE = ValueError  # an array of 4 dimensions, a light of 2 values
elif NAME == "cv2.ptm":
    if not hasattr(cv2, "ptm"):
        raise ImportError("PTMKIT_PYTHON_MODULE=cv2.ptm, but %s (OpenCV %s) has no ptm module"
                          % (cv2.__file__, cv2.__version__))
    ptmkit = cv2.ptm
    error = cv2.error
    BAD_TYPE = BAD_VALUE = (cv2.error, TypeError, ValueError)
else:
    raise ImportError("PTMKIT_PYTHON_MODULE must be 'ptmkit' or 'cv2.ptm', not %r" % NAME)
