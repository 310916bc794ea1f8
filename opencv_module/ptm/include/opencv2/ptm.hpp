// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm), laid out like an opencv_contrib module.

#ifndef OPENCV_PTM_HPP
#define OPENCV_PTM_HPP

#include "opencv2/ptm/io.hpp"
#include "opencv2/ptm/relight.hpp"
#include "opencv2/ptm/fit.hpp"
#include "opencv2/ptm/lights.hpp"
#include "opencv2/ptm/synthesis.hpp"

/**
@defgroup ptm Polynomial Texture Maps

Polynomial Texture Maps (PTMs) @cite Malzbender2001 store, per pixel, a biquadratic function of the
light direction: \f$L(l_u,l_v) = a_0 l_u^2 + a_1 l_v^2 + a_2 l_u l_v + a_3 l_u + a_4 l_v + a_5\f$, where
\f$(l_u, l_v)\f$ is the projection of the unit light vector on the image plane. They are fitted from
photographs taken with a fixed camera under several known lights, and can be relit for any light.
This module fits, reads, writes and relights them, estimates light directions from a chrome sphere,
and synthesizes larger or tileable PTMs from an example by block quilting @cite EfrosFreeman2001 in an
orthonormal function space, following @cite HelOr2003.

Namespace for all functions is `cv::ptm`. All the work is done by the ptmkit core library; the module
converts between cv::Mat and the core's types and reports every failure as a cv::Exception.

### Conventions
- **Light directions**: x to the image's right, y to the image's **top**, z toward the camera. A set of
  N lights is an N×3 (or N×1 3-channel) `CV_32F` or `CV_64F` matrix; every function normalises the rows itself.
- **Images** are 8U, 16U or 32F with 1 or 3 channels, **BGR** like the rest of OpenCV. 8-bit samples
  map to [0,1] by /255, 16-bit by /65535, float samples are taken as they are.
- **Coefficients** are in the core's float units (the .ptm file's value / 255: color in [0,1], and
  L ≈ 1 for a fully lit matte pixel). A PTM is one `CV_32FC(9)` Mat for LRGB PTMs
  (channels a0..a5, then B, G, R) or one `CV_32FC(18)` Mat for RGB PTMs (a0..a5 of B, then of G,
  then of R). Rows are top first (the .ptm file's bottom-up storage is handled when reading/writing).
- **Threads**: the functions use `cv::getNumThreads()` threads; results never depend on the count.
  A cv::ptm::Relighter (createRelighter) may be used from several threads at once.
- **Errors**: wrong types, sizes or counts raise cv::Exception from `CV_Check*` / `CV_Assert` /
  `CV_Error` with a message naming the argument (e.g. "fitPTM needs at least 6 images");
  failures reported by the core (bad files, degenerate lights, bad parameters) raise cv::Exception
  with code `cv::Error::StsError` and the core's message. Every function accepts ROIs
  (non-continuous Mats) and rejects empty inputs.
*/

#endif  // OPENCV_PTM_HPP
