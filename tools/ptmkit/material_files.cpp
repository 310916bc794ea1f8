// SPDX-License-Identifier: Apache-2.0
#include "material_files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

#include "image_load.hpp"
#include "image_save.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/height.hpp"
#include "ptm/photo_io/writer.hpp"
#include "ptm/relight.hpp"

namespace ptmkit {
namespace fs = std::filesystem;

std::vector<std::uint8_t> loadMask(const std::string& path, int width, int height) {
    const Image img = loadImage(path);
    if (img.width != width || img.height != height)
        throw ptm::Error("mask is " + std::to_string(img.width) + "x" + std::to_string(img.height) + ", the input " +
                             std::to_string(width) + "x" + std::to_string(height),
                         path, "size");
    std::vector<std::uint8_t> mask(std::size_t(width) * height);
    const std::size_t sample = img.type == ptm::SampleType::U8 ? 1 : img.type == ptm::SampleType::U16 ? 2 : 4;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        const std::uint8_t* p = &img.bytes[i * img.channels * sample];
        bool on = false;
        if (img.type == ptm::SampleType::F32) {
            float f;
            std::memcpy(&f, p, 4);
            on = f > 0;
        } else {
            for (std::size_t b = 0; b < sample; ++b) on = on || p[b] != 0;
        }
        mask[i] = on;
    }
    return mask;
}

bool tileableOrSay(const std::string& input, int width, int height, const std::vector<float>& normals) {
    const double ratio = ptm::seamStepRatio(width, height, 3, normals);
    if (ratio <= 2.0) return true;
    std::fprintf(stderr,
                 "ptmkit: %s does not tile (its normals step %.1fx more across the wrap-around seam than "
                 "between neighbours): --tile ignored, integrating with real borders\n",
                 input.c_str(), ratio);
    return false;
}

std::vector<std::uint8_t> heightPng(int width, int height, const std::vector<float>& heights) {
    const auto [lo, hi] = std::minmax_element(heights.begin(), heights.end());
    const double min = *lo, range = std::max(double(*hi) - min, 1e-12);
    std::vector<std::uint16_t> samples(heights.size());
    for (std::size_t i = 0; i < heights.size(); ++i)
        samples[i] = std::uint16_t(std::lround(std::clamp((heights[i] - min) / range, 0.0, 1.0) * 65535));
    char text[64];
    auto number = [&](double v) {
        std::snprintf(text, sizeof text, "%.9g", v);
        return std::string(text);
    };
    return ptm::photo_io::encodePng(
        width, height, 1, 16, samples.data(),
        {{"ptm:height_min", number(min)},
         {"ptm:height_max", number(min + range)},
         {"Description", "relief in pixels: z = ptm:height_min + v / 65535 * (ptm:height_max - ptm:height_min)"}});
}

const OutputKind kMaterialOutput{{"gltf", "glb"}};

MaterialLayout materialLayoutFor(const std::string& out) {
    const std::string ext = fileExtension(out);
    if (ext == "gltf") return MaterialLayout::Gltf;
    if (ext == "glb") return MaterialLayout::Glb;
    if (ext.empty() || out.back() == '/' || fs::is_directory(out)) return MaterialLayout::Folder;
    throw UsageError("-o '" + out + "': a .gltf, a .glb or a folder for loose maps");
}

namespace {

std::vector<std::uint8_t> png8(int w, int h, int channels, const std::vector<float>& values, auto&& map) {
    std::vector<std::uint8_t> bytes(values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
        bytes[i] = std::uint8_t(std::lround(std::clamp(double(map(values[i], i % channels)), 0.0, 1.0) * 255));
    return ptm::photo_io::encodePng(w, h, channels, 8, bytes.data());
}

}  // namespace

std::vector<std::string> writeMaterial(const std::string& out, const ptm::MaterialMaps& maps, bool tiled,
                                       bool dxNormals) {
    const int w = maps.width, h = maps.height;
    const MaterialLayout layout = materialLayoutFor(out);
    auto identity = [](float v, std::size_t) { return v; };
    const auto base = png8(w, h, 3, maps.baseColour, identity);
    const float ySign = dxNormals && layout == MaterialLayout::Folder ? -1.0f : 1.0f;
    const auto normal =
        png8(w, h, 3, maps.normals, [&](float v, std::size_t c) { return ((c == 1 ? ySign : 1) * v + 1) / 2; });
    const auto height = heightPng(w, h, maps.heights);

    std::vector<std::pair<std::string, std::vector<std::uint8_t>>> files;  // path, bytes
    if (layout == MaterialLayout::Folder) {
        files = {{"basecolor.png", base},
                 {"normal.png", normal},
                 {"roughness.png", png8(w, h, 1, maps.roughness, identity)},
                 {"ao.png", png8(w, h, 1, maps.occlusion, identity)},
                 {"height.png", height}};
        // Nothing overwritten but the maps themselves: a folder holding anything else is refused.
        if (fs::exists(out)) {
            std::set<std::string> ours;
            for (const auto& f : files) ours.insert(f.first);
            for (const auto& entry : fs::directory_iterator(out))
                if (!ours.count(entry.path().filename().string()))
                    throw ptm::Error("the output folder holds other files (" + entry.path().filename().string() +
                                         "): choose an empty or new folder",
                                     out);
        } else {
            fs::create_directories(out);
        }
        for (auto& f : files) f.first = (fs::path(out) / f.first).string();
    } else {
        // Occlusion in R, roughness in G, metallic (0) in B: glTF's occlusion and metallicRoughness textures.
        std::vector<float> orm(3 * std::size_t(w) * h, 0.0f);
        for (std::size_t i = 0; i < maps.roughness.size(); ++i)
            orm[3 * i] = maps.occlusion[i], orm[3 * i + 1] = maps.roughness[i];
        const fs::path path(out);
        const std::string stem = path.stem().string();
        const fs::path folder = path.parent_path();
        ptm::GltfMaterial g;
        g.name = stem;
        g.width = w, g.height = h, g.tiled = tiled;
        g.baseColourUri = stem + "_basecolor.png", g.normalUri = stem + "_normal.png", g.ormUri = stem + "_orm.png";
        g.heightUri = stem + "_height.png";
        const auto ormPng = png8(w, h, 3, orm, identity);
        if (layout == MaterialLayout::Gltf) {
            const std::string json = ptm::encodeMaterialGltf(g);
            files = {{out, std::vector<std::uint8_t>(json.begin(), json.end())},
                     {(folder / g.baseColourUri).string(), base},
                     {(folder / g.normalUri).string(), normal},
                     {(folder / g.ormUri).string(), ormPng}};
        } else {
            g.baseColourPng = base, g.normalPng = normal, g.ormPng = ormPng;
            files = {{out, ptm::encodeMaterialGlb(g)}};
        }
        files.push_back({(folder / g.heightUri).string(), height});
    }
    std::vector<std::string> written;
    for (const auto& [path, bytes] : files) {
        ptm::writeFileAtomically(path, bytes);
        written.push_back(path);
    }
    return written;
}

void materialToFiles(const std::string& input, const ptm::Ptm& ptm, const std::string& out, const Args& args) {
    Progress progress("material", args.quiet());
    const ptm::Exec exec = makeExec(args, &progress);
    std::vector<std::uint8_t> mask;
    if (const auto m = args.get("mask")) mask = loadMask(*m, ptm.width(), ptm.height());
    ptm::MaterialParams params;
    params.mask = mask;
    if (args.has("tile"))
        params.periodic = tileableOrSay(input, ptm.width(), ptm.height(), ptm::computeNormals(ptm, exec));
    const ptm::MaterialMaps maps = ptm::computeMaterial(ptm, params, exec);
    progress.done();
    writeMaterial(out, maps, params.periodic, args.get("convention", "gl") == "dx");
}

}  // namespace ptmkit
