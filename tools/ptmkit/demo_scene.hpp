// SPDX-License-Identifier: Apache-2.0
#pragma once
// The demo's own capture: a procedural relief material (pebbles in grainy sand) rendered under
// many lights with Lambertian shading and cast shadows, like photos from a light dome.

#include <cstdint>
#include <vector>

#include "ptm/model.hpp"

namespace ptmkit::demo {

/// A height field with an albedo, rows top-first. Heights are in pixel units.
struct Relief {
    int width = 0, height = 0;
    std::vector<float> heights;  ///< width*height
    std::vector<float> albedo;   ///< width*height*3, linear RGB in [0,1]
};

/// Pebbles of varied size and colour on sand; `seed` makes another instance of the same material.
Relief makePebbles(int width, int height, std::uint32_t seed);

/// `count` light directions spread over the hemisphere (golden-angle spiral, elevations 20°..80°).
std::vector<ptm::Vec3> domeLights(int count);

/// The relief photographed (orthographic camera on +z) under a distant light: albedo * (ambient +
/// max(0, n.l) * unshadowed). 8-bit RGB, rows top-first.
std::vector<std::uint8_t> photograph(const Relief& relief, ptm::Vec3 light, float ambient = 0.04f);

}  // namespace ptmkit::demo
