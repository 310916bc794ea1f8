// SPDX-License-Identifier: Apache-2.0
#pragma once
// The synthetic bumpy LRGB PTM of the synthesis tests, from the test-support library
// (ptm_test/synthetic.hpp), so they run without the shared data.

#include "ptm_test/synthetic.hpp"

namespace ptm::test {

using ptm_test::bumpyPtm;

}  // namespace ptm::test
