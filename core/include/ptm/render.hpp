// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file render.hpp
/// CPU rendering of a PTM texture mapped onto a 3D object (the paper's Figure 1), the reference for
/// the WebGL viewer and what `ptmkit demo` shows; and the demo's own capture, a procedural relief
/// photographed under many lights.

#include <cstdint>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"

namespace ptm {

struct SphereRender {
    int size = 256;                        ///< output is size x size pixels, the sphere fills it
    float repeatU = 2.0f;                  ///< texture repeats around the equator
    float repeatV = 1.0f;                  ///< texture repeats from pole to pole
    Vec3 background{0.12f, 0.12f, 0.13f};  ///< RGB in [0,1]
};

/// A sphere (orthographic camera on +z, light `worldLight` in camera space: x right, y up, z toward the
/// camera) textured with the PTM: every fragment is relit with the light expressed in its own tangent
/// frame (tangent = direction of increasing texture x, bitangent = texture up, normal), so opposite
/// sides of the sphere see opposite light directions. Fragments facing away from the light are black,
/// and the shading fades to black smoothly as N.L goes from 0.2 to 0 (the terminator).
/// Returns a size x size image. Texture lookups are bilinear and wrap around.
Image8 renderSpherePtm(const Ptm& texture, Vec3 worldLight, const SphereRender& opts = {}, const Exec& exec = {});

/// The same sphere with a conventional texture: the PTM relit once at `bakedLight` (its lighting
/// baked in, like a photograph), then shaded by the sphere's geometry, max(0, N.L) / bakedLight.z.
Image8 renderSphereConventional(const Ptm& texture, Vec3 bakedLight, Vec3 worldLight, const SphereRender& opts = {},
                                const Exec& exec = {});

/// A height field with an albedo, rows top first; heights in pixel units.
struct Relief {
    int width = 0, height = 0;
    std::vector<float> heights;  ///< width * height
    std::vector<float> albedo;   ///< width * height * 3, linear RGB in [0, 1]
};

/// Pebbles of varied size and colour on grainy sand, periodic (it tiles); `seed` makes another
/// instance of the same material. Throws ptm::Error for an empty size.
Relief pebbleRelief(int width, int height, std::uint32_t seed);

/// `count` light directions over the hemisphere: a golden-angle spiral, elevations 20°..80°.
std::vector<Vec3> spiralDomeLights(int count);

/// The relief photographed by an orthographic camera on +z under a distant light (x right, y up):
/// albedo · (ambient + max(0, n·l)), 0 where another part of the relief casts a shadow. 8-bit
/// RGB, width * height * 3 bytes, rows top first; the same bytes at every thread count.
std::vector<std::uint8_t> photographRelief(const Relief& relief, Vec3 light, float ambient = 0.04f,
                                           const Exec& exec = {});

}  // namespace ptm
