// SPDX-License-Identifier: Apache-2.0
#pragma once
// The sphere diagnostics' drawing (sphere.cpp), shared by the one-sphere and several-sphere pictures.
#include <span>

#include "ptm/image.hpp"
#include "ptm/lights.hpp"

namespace ptm::detail {

/// Draws the circle (green) and each found highlight (red cross, its index in yellow digits).
void drawSphere(Image8& im, const Circle& sphere, std::span<const Highlight> highlights);

}  // namespace ptm::detail
