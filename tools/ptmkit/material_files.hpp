// SPDX-License-Identifier: Apache-2.0
#pragma once
// The files of `height`, `material` and `synth --material`: masks read, reliefs and material maps
// encoded (PNG with libpng, PLY and glTF by the core) and written. The maps themselves come from
// the core (ptm/height.hpp, ptm/material.hpp); this only translates them to files.

#include <cstdint>
#include <string>
#include <vector>

#include "cli.hpp"
#include "file_plan.hpp"
#include "ptm/material.hpp"
#include "ptm/model.hpp"

namespace ptmkit {

/// A mask image (any photo format) as one byte per pixel, nonzero where its first channel is.
/// ptm::Error naming the file when its size is not width x height.
std::vector<std::uint8_t> loadMask(const std::string& path, int width, int height);

/// `--tile` asked: whether the normals wrap (ptm::seamStepRatio <= 2); when they do not, says so
/// on stderr, naming `input`, and returns false (integrate with real borders instead).
bool tileableOrSay(const std::string& input, int width, int height, const std::vector<float>& normals);

/// The relief as a 16-bit grey PNG: (z - min) / (max - min), min and max (pixel units) in tEXt
/// chunks "ptm:height_min", "ptm:height_max" (and a readable "Description").
std::vector<std::uint8_t> heightPng(int width, int height, const std::vector<float>& heights);

/// Where `material -o OUT` writes: OUT.gltf (+ PNGs beside it), OUT.glb (+ the height PNG beside
/// it) or a folder of loose maps (OUT without extension, or ending in '/').
enum class MaterialLayout { Gltf, Glb, Folder };
/// The file types of a material: .gltf, .glb (for FilePlan).
extern const OutputKind kMaterialOutput;
MaterialLayout materialLayoutFor(const std::string& out);

/// Encodes every file of the material first, then checks the destination (a folder holding
/// files other than the maps' names: ptm::Error naming one, nothing written) and writes each
/// file atomically. `dxNormals` flips y in the loose normal map (glTF's is always +y up).
/// Returns the paths written.
std::vector<std::string> writeMaterial(const std::string& out, const ptm::MaterialMaps& maps, bool tiled,
                                       bool dxNormals);

/// The whole `material` step for a loaded PTM (also `synth --material`): --tile (checked with
/// tileableOrSay), --mask, --convention from `args`; progress on stderr unless --quiet.
void materialToFiles(const std::string& input, const ptm::Ptm& ptm, const std::string& out, const Args& args);

}  // namespace ptmkit
