// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file ptm.hpp
/// Umbrella header: the whole public API of the ptmkit core (namespace ptm). Including the
/// individual headers instead keeps compile times down; docs/architecture.md says what each holds.

#include "ptm/version.hpp"

#include "ptm/error.hpp"
#include "ptm/exec.hpp"
#include "ptm/model.hpp"
#include "ptm/simd.hpp"

#include "ptm/coeff_image.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/image.hpp"
#include "ptm/rti.hpp"
#include "ptm/web_rti.hpp"

#include "ptm/fit.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm/lights.hpp"

#include "ptm/relight.hpp"
#include "ptm/reflectance.hpp"
#include "ptm/render.hpp"

#include "ptm/basis.hpp"
#include "ptm/synth.hpp"
#include "ptm/height.hpp"
#include "ptm/material.hpp"
