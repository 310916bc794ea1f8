// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file material.hpp
/// A PTM as a physically based material: the maps engines load (base colour, tangent-space
/// normals, roughness, occlusion, height) and a glTF 2.0 scene that uses them.
/// How each map is made: docs/materials.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/model.hpp"

namespace ptm {

struct MaterialParams {
    bool periodic = false;               ///< the texture tiles: height and occlusion wrap around its borders
    bool robust = true;                  ///< the height's robust variant (HeightParams::robust)
    std::span<const std::uint8_t> mask;  ///< width*height, nonzero = use (HeightParams::mask)
};

/// The maps, each width*height pixels, rows top first.
struct MaterialMaps {
    int width = 0, height = 0;
    std::vector<float> baseColour;  ///< RGB in [0, 1], the file's encoding (sRGB photos: sRGB)
    std::vector<float> normals;     ///< unit x, y, z (x right, y up: OpenGL tangent space)
    std::vector<float> roughness;   ///< [0, 1], 1 = a matte (Lambertian) lobe
    std::vector<float> occlusion;   ///< [0, 1], 1 = the whole hemisphere visible
    std::vector<float> heights;     ///< pixel units, zero mean over the mask
};

/// The per-pixel maps only (base colour, normals, roughness; heights and occlusion left empty):
/// what needs no integration (the viewer's material view). Throws as computeMaterial.
MaterialMaps computeSurfaceMaps(const Ptm& ptm, const Exec& exec = {});

/// The maps of a PTM. Throws ptm::Error (naming field "coefficients") when no pixel reflects
/// light (an all-black PTM has no usable normals), and as integrateNormals for the mask.
MaterialMaps computeMaterial(const Ptm& ptm, const MaterialParams& params = {}, const Exec& exec = {});

/// How albedoMap takes each pixel's light-independent colour.
enum class AlbedoMethod {
    Peak,   ///< lit along its own normal: at the maximum of the luminance polynomial (polynomialNormal),
            ///< where a matte pixel's L = albedo · (n·l) is the albedo; RGB evaluates every colour there
    Mean,   ///< the mean over the unit disk of light directions: a0/4 + a1/4 + a5 per polynomial
    Front,  ///< relit by a light at (0, 0, 1): keeps the relief's shading
};

/// A light-independent colour map (the "base colour" of engines, by the polynomial alone; the
/// Lambertian fit of computeMaterial is the other): width*height RGB in [0, 1], rows top first.
std::vector<float> albedoMap(const Ptm& ptm, AlbedoMethod method, const Exec& exec = {});

/// Ambient occlusion of a relief (pixel units): per pixel, the cosine-weighted fraction of the
/// sky above the horizon found along 16 directions within `radius` pixels.
std::vector<float> reliefOcclusion(int width, int height, std::span<const float> heights, bool periodic,
                                   int radius = 24);

/// The glTF 2.0 scene of a material: a square-pixel plane (1 unit wide, lying on y = 0, facing +y)
/// or, when `tiled`, 2 x 2 repeats of the texture on a plane twice as large; one metallic-
/// roughness material (metallic 0) with a base-colour, a normal and an occlusion-roughness-metallic
/// (R occlusion, G roughness, B 0) texture. Images are given by URI (a .gltf beside its PNGs) or
/// by bytes (a .glb that holds them); the height map's URI goes in the material's extras.
struct GltfMaterial {
    std::string name = "material";
    int width = 1, height = 1;  ///< texture size, for the plane's aspect
    bool tiled = false;
    std::string baseColourUri, normalUri, ormUri, heightUri;
    std::vector<std::uint8_t> baseColourPng, normalPng, ormPng;  ///< for encodeMaterialGlb
};
/// glTF JSON text, the geometry in a base64 data URI, images by URI.
std::string encodeMaterialGltf(const GltfMaterial& material);
/// A binary glTF (.glb) with the geometry and the three PNG images inside.
std::vector<std::uint8_t> encodeMaterialGlb(const GltfMaterial& material);

}  // namespace ptm
