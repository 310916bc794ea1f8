// SPDX-License-Identifier: Apache-2.0
#pragma once
// Fixtures of the relight suites, from the test-support library: PTMs built from explicit or
// seeded random coefficients, and their OpenCV-like interleaved copies.

#include "ptm/model.hpp"
#include "ptm/relight.hpp"
#include "ptm_test/synthetic.hpp"

namespace ptm::test {

using ptm_test::interleaveBgr;
using ptm_test::Interleaved;
using ptm_test::onePixel;
using ptm_test::randomPtm;

}  // namespace ptm::test
