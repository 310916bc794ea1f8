// SPDX-License-Identifier: Apache-2.0
// The OpenImageIO bridge module of the ptmkit tool (see ptmkit_oiio_bridge.h).
#include "ptmkit_oiio_bridge.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

int fail(char* error, std::size_t size, const std::string& message) {
    if (error && size) std::snprintf(error, size, "%s", message.c_str());
    return 1;
}

char* duplicate(const std::string& s) {
    char* p = static_cast<char*>(std::malloc(s.size() + 1));
    if (p) std::memcpy(p, s.c_str(), s.size() + 1);
    return p;
}

std::string lastError(const OIIO::ImageInput* in) {
    std::string e = in ? in->geterror() : OIIO::geterror();
    return e.empty() ? "unknown OpenImageIO error" : e;
}

// What a header declares is checked against the file before OpenImageIO allocates for it: a
// mutated 1.6 KB TIFF declaring 16384 x 16384 tiles makes OpenImageIO 2.4 allocate and zero-fill
// 6 GB for its first tile. Up to kAlwaysTried bytes any declaration is cheap enough to try.
constexpr std::uint64_t kAlwaysTried = std::uint64_t(64) << 20;
// A compressed image larger than this many times its file is taken for a corrupt header
// (deflate, the usual EXR and TIFF codec, cannot exceed 1032:1).
constexpr std::uint64_t kMaxCompressionRatio = 10000;
// Subimages and MIP levels looked at: a coefficient image has one.
constexpr int kMaxLevels = 256;
// Rows decoded per call: the output grows as rows are decoded, not from the header's sizes.
constexpr std::uint64_t kRowsChunkBytes = std::uint64_t(16) << 20;

std::string megabytes(std::uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f MB", double(bytes) / double(1 << 20));
    return text;
}

std::string dimensions(const OIIO::ImageSpec& spec) {
    return std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" + std::to_string(spec.nchannels);
}

// Header fields multiply past 64 bits: sizes saturate instead of wrapping.
std::uint64_t saturatingAdd(std::uint64_t a, std::uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
std::uint64_t saturatingMul(std::uint64_t a, std::uint64_t b) {
    std::uint64_t product;
    return __builtin_mul_overflow(a, b, &product) ? UINT64_MAX : product;
}

std::uint64_t physicalMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGESIZE);
    return pages > 0 && pageSize > 0 ? std::uint64_t(pages) * std::uint64_t(pageSize) : UINT64_MAX;
}

// Why a unit OpenImageIO or OpenEXR allocates and decodes at once (a tile, a TIFF strip) is no
// part of a real image: larger than both kAlwaysTried and its image. Empty when it is not.
std::string unitProblem(const std::string& where, const std::string& pixels, std::uint64_t unitBytes,
                        std::uint64_t imageBytes, const char* unit) {
    if (unitBytes <= std::max(kAlwaysTried, imageBytes)) return {};
    return where + " declares " + pixels + " pixels decoded in " + megabytes(unitBytes) + " " + unit +
           ": a corrupt header";
}

// The scanlines an OpenEXR compression codes together (OpenEXR allocates a chunk's worth of the
// data window's width when it opens a file): NONE, RLE, ZIPS 1; ZIP, PXR24 16; PIZ, B44, B44A,
// DWAA 32; DWAB 256. An unknown code is OpenEXR's to refuse.
std::uint64_t exrLinesPerChunk(std::uint8_t compression) {
    static constexpr std::uint64_t kLines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
    return compression < std::size(kLines) ? kLines[compression] : 1;
}

// The bytes OpenEXR reads for a value of a fixed-size attribute type (0 for the others: strings,
// vectors and unknown types are read to their declared length, channel lists and previews by
// their contents).
std::size_t exrFixedValueBytes(const std::string& type) {
    static const std::pair<const char*, std::size_t> kFixed[] = {{"box2i", 16},
                                                                 {"box2f", 16},
                                                                 {"chromaticities", 32},
                                                                 {"compression", 1},
                                                                 {"deepImageState", 1},
                                                                 {"double", 8},
                                                                 {"envmap", 1},
                                                                 {"float", 4},
                                                                 {"int", 4},
                                                                 {"keycode", 28},
                                                                 {"lineOrder", 1},
                                                                 {"m33f", 36},
                                                                 {"m33d", 72},
                                                                 {"m44f", 64},
                                                                 {"m44d", 128},
                                                                 {"rational", 8},
                                                                 {"tiledesc", 9},
                                                                 {"timecode", 8},
                                                                 {"v2i", 8},
                                                                 {"v2f", 8},
                                                                 {"v2d", 16},
                                                                 {"v3i", 12},
                                                                 {"v3f", 12},
                                                                 {"v3d", 24}};
    for (const auto& [name, bytes] : kFixed)
        if (type == name) return bytes;
    return 0;
}

// What an OpenEXR file's headers (every part) declare, read before OpenImageIO opens it: OpenEXR
// allocates each attribute's value from its declared length and its tile buffers from the tile
// sizes when it opens the file (a 426-byte file declaring 8192 x 8192 tiles of three float
// channels: 768 MB, and seconds under ASan; a 631-byte one 196609 pixels wide, 151 MB for a ZIP
// chunk of 16 lines of 3 rows). Fields it cannot find are left to OpenEXR to report.
std::string exrHeaderProblem(const char* path) {
    std::vector<char> head(std::size_t(1) << 20);
    std::ifstream file(path, std::ios::binary);
    file.read(head.data(), std::streamsize(head.size()));
    const std::size_t size = std::size_t(file.gcount());
    const std::uint64_t fileBytes = OIIO::Filesystem::file_size(path);
    const auto u32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (int i = 3; i >= 0; --i) v = v << 8 | std::uint8_t(head[at + std::size_t(i)]);
        return v;
    };
    if (size < 8 || u32(0) != 20000630) return {};  // not OpenEXR's magic number
    const bool multipart = u32(4) & 0x1000;
    std::size_t at = 8;
    // The NUL-terminated name at `at`, moved past (empty, `at` at the end, when none ends in the bytes read).
    const auto name = [&]() -> std::string {
        const auto end = std::find(head.begin() + std::ptrdiff_t(at), head.begin() + std::ptrdiff_t(size), '\0');
        if (end == head.begin() + std::ptrdiff_t(size)) {
            at = size;  // no more fields
            return {};
        }
        std::string n(head.begin() + std::ptrdiff_t(at), end);
        at = std::size_t(end - head.begin()) + 1;
        return n;
    };
    for (int part = 0; part < kMaxLevels && at < size; ++part) {
        std::uint64_t pixelBytes = 0, tileWidth = 0, tileHeight = 0, width = 0, height = 0, chunkLines = 1;
        int channels = 0;
        for (std::string attribute = name(); !attribute.empty(); attribute = name()) {
            const std::string type = name();
            if (at + 4 > size) return {};  // an empty type is still a type: OpenEXR reads its length
            const std::uint32_t length = u32(at);
            at += 4;
            if (length > fileBytes - at)
                return "attribute " + attribute + " declares " + std::to_string(length) + " bytes, the file holds " +
                       std::to_string(fileBytes);
            if (length > size - at) return {};  // a header past the bytes read: OpenEXR checks it
            // OpenEXR reads a value by its type, not its declared length, and the next attribute
            // from where that ended: a channel list runs to its empty name, fixed types have their
            // own sizes. A parse by the lengths drifts from OpenEXR's on a mutated file (which then
            // read a 2 GB string attribute that this parse never saw).
            std::size_t value = length;
            if (type == "chlist") {
                std::size_t c = at;
                for (; c < size && head[c] != '\0'; c += 16, ++channels) {
                    c = std::size_t(
                            std::find(head.begin() + std::ptrdiff_t(c), head.begin() + std::ptrdiff_t(size), '\0') -
                            head.begin()) +
                        1;
                    if (c + 16 > size) return {};
                    pixelBytes += u32(c) == 1 ? 2 : 4;  // HALF; UINT and FLOAT
                }
                if (c >= size) return {};
                value = c + 1 - at;
            } else if (const std::size_t fixed = exrFixedValueBytes(type)) {
                value = fixed;
                if (at + value > size) return {};
                if (type == "tiledesc") tileWidth = u32(at), tileHeight = u32(at + 4);
                if (type == "compression") chunkLines = exrLinesPerChunk(std::uint8_t(head[at]));
                if (attribute == "dataWindow" && type == "box2i") {
                    width = std::uint64_t(std::int64_t(std::int32_t(u32(at + 8))) - std::int32_t(u32(at)) + 1);
                    height = std::uint64_t(std::int64_t(std::int32_t(u32(at + 12))) - std::int32_t(u32(at + 4)) + 1);
                }
            } else if (type == "preview") {  // width, height, then 4 bytes a pixel, allocated first
                if (at + 8 > size) return {};
                const std::uint64_t previewBytes = saturatingMul(saturatingMul(u32(at), u32(at + 4)), 4);
                if (previewBytes > fileBytes)
                    return "attribute " + attribute + " declares a " + std::to_string(u32(at)) + "x" +
                           std::to_string(u32(at + 4)) + " preview, the file holds " + std::to_string(fileBytes) +
                           " bytes";
                value = std::size_t(8 + previewBytes);
                if (at + value > size) return {};
            }
            at += value;
        }
        // OpenEXR's buffer for one tile, or for one chunk of scanlines of the data window's width.
        const bool tiled = tileWidth > 0;
        const std::uint64_t unitBytes = tiled ? saturatingMul(saturatingMul(tileWidth, tileHeight), pixelBytes)
                                              : saturatingMul(saturatingMul(chunkLines, width), pixelBytes);
        const std::string problem = unitProblem(
            "part " + std::to_string(part),
            std::to_string(width) + "x" + std::to_string(height) + "x" + std::to_string(channels), unitBytes,
            saturatingMul(saturatingMul(width, height), pixelBytes), tiled ? "tiles" : "scanline chunks");
        if (!problem.empty() || !multipart || (at < size && head[at] == '\0')) return problem;
    }
    return {};
}

// Why the sizes `in`'s header declares (every subimage and MIP level, and the tile or TIFF strip
// OpenImageIO decodes at once) cannot be what a file of `fileBytes` holds; empty when they can.
// Leaves `in` at subimage 0, level 0.
std::string implausibleSizes(OIIO::ImageInput& in, std::uint64_t fileBytes) {
    std::uint64_t declared = 0;
    bool uncompressed = true;
    int levels = 0;
    for (int subimage = 0; in.seek_subimage(subimage, 0); ++subimage) {
        for (int level = 0; in.seek_subimage(subimage, level); ++level) {
            if (++levels > kMaxLevels)
                return "more than " + std::to_string(kMaxLevels) + " subimages and MIP levels declared";
            const OIIO::ImageSpec& spec = in.spec();
            const std::string where = "subimage " + std::to_string(subimage) + " level " + std::to_string(level);
            if (spec.deep) return "deep data (" + where + ") is not a coefficient image";
            const std::uint64_t bytes = spec.image_bytes(true);
            // The unit OpenImageIO allocates and decodes at once, whatever part of it the image covers.
            std::uint64_t unit = spec.tile_width ? spec.tile_bytes(true) : 0;
            const int rowsPerStrip = spec.get_int_attribute("tiff:RowsPerStrip", 0);
            if (!spec.tile_width && rowsPerStrip > spec.height)
                unit = saturatingMul(spec.scanline_bytes(true), std::uint64_t(rowsPerStrip));
            if (std::string problem =
                    unitProblem(where, dimensions(spec), unit, bytes, spec.tile_width ? "tiles" : "strips");
                !problem.empty())
                return problem;
            const std::string codec =
                spec.get_string_attribute("compression");  // absent: nothing known, the ratio applies
            uncompressed = uncompressed && codec.substr(0, codec.find(':')) == "none";
            declared = saturatingAdd(declared, bytes);
        }
    }
    in.seek_subimage(0, 0);
    if (declared <= kAlwaysTried) return {};
    if (uncompressed && declared > fileBytes)
        return "the header declares " + megabytes(declared) + " of uncompressed pixels, the file holds " +
               std::to_string(fileBytes) + " bytes";
    if (declared / kMaxCompressionRatio > fileBytes)
        return "the header declares " + megabytes(declared) + " of pixels, over " +
               std::to_string(kMaxCompressionRatio) + " times the file's " + std::to_string(fileBytes) +
               " bytes: a corrupt header";
    return {};
}

using FloatBuffer = std::unique_ptr<float, decltype(&std::free)>;

// OpenImageIO's read_scanlines converts through a buffer of whole chunks: at least 256 rows (its
// "read_chunk") rounded up to a multiple of the TIFF strip (64 rows when none), however few rows
// are asked for. A 631-byte EXR 196609 pixels wide made it allocate 2.4 GB to read 3 rows.
std::uint64_t conversionChunkBytes(const OIIO::ImageSpec& spec) {
    const std::uint64_t row = spec.scanline_bytes(true);
    const std::uint64_t strip = std::uint64_t(std::max(1, spec.get_int_attribute("tiff:RowsPerStrip", 64)));
    std::uint64_t rows = std::max<std::uint64_t>((std::uint64_t(1) << 26) / std::max<std::uint64_t>(row, 1), 256);
    rows = saturatingMul((rows + strip - 1) / strip, strip);
    return saturatingMul(rows, row);
}

// Subimage 0 as float, read a few rows (or one row of tiles) at a time into a buffer that grows
// with the rows decoded: a header whose pixels are missing fails before its size is allocated.
bool readRows(OIIO::ImageInput& in, const OIIO::ImageSpec& spec, FloatBuffer& pixels) {
    const std::uint64_t rowValues = std::uint64_t(spec.width) * std::uint64_t(spec.nchannels);
    const std::uint64_t total = rowValues * std::uint64_t(spec.height);
    int rowsPerRead =
        int(std::clamp<std::uint64_t>(kRowsChunkBytes / (rowValues * sizeof(float)), 1, std::uint64_t(spec.height)));
    if (spec.tile_width) rowsPerRead = std::max(1, rowsPerRead / spec.tile_height) * spec.tile_height;
    // Rows whose conversion chunk would be large are read one at a time (read_scanline's buffer
    // is one row).
    const bool rowByRow = !spec.tile_width && conversionChunkBytes(spec) > kAlwaysTried;
    std::uint64_t capacity = 0;
    for (int y = 0; y < spec.height; y += rowsPerRead) {
        const int rows = std::min(rowsPerRead, spec.height - y);
        const std::uint64_t needed = std::uint64_t(y + rows) * rowValues;
        if (needed > capacity) {
            capacity = std::min(total, std::max(needed, 2 * capacity));
            float* grown = static_cast<float*>(std::realloc(pixels.get(), capacity * sizeof(float)));
            if (!grown) return false;
            (void)pixels.release();
            pixels.reset(grown);
        }
        float* at = pixels.get() + std::uint64_t(y) * rowValues;
        if (rowByRow) {
            for (int r = 0; r < rows; ++r)
                if (!in.read_scanline(spec.y + y + r, spec.z, OIIO::TypeDesc::FLOAT, at + std::uint64_t(r) * rowValues))
                    return false;
            continue;
        }
        const bool ok = spec.tile_width
                            ? in.read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + y, spec.y + y + rows, spec.z,
                                            spec.z + 1, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, at)
                            : in.read_scanlines(0, 0, spec.y + y, spec.y + y + rows, spec.z, 0, spec.nchannels,
                                                OIIO::TypeDesc::FLOAT, at);
        if (!ok) return false;
    }
    return true;
}

}  // namespace

extern "C" int ptmkit_oiio_abi(void) { return PTMKIT_OIIO_BRIDGE_ABI; }

extern "C" int ptmkit_oiio_encode(const char* path, const ptmkit_oiio_image* image, unsigned char** bytes,
                                  std::size_t* size, char* error, std::size_t error_size) {
    try {
        std::vector<unsigned char> buffer;
        OIIO::Filesystem::IOVecOutput proxy(buffer);
        auto out = OIIO::ImageOutput::create(path, &proxy);
        if (!out) return fail(error, error_size, "no OpenImageIO writer for this file type: " + OIIO::geterror());
        if (!out->supports("ioproxy"))
            return fail(error, error_size,
                        std::string("the OpenImageIO ") + out->format_name() + " writer cannot encode to memory");
        OIIO::ImageSpec spec(image->width, image->height, image->channels, OIIO::TypeDesc::FLOAT);
        if (image->channel_names) {
            spec.channelnames.clear();
            for (int c = 0; c < image->channels; ++c) spec.channelnames.emplace_back(image->channel_names[c]);
            spec.alpha_channel = -1;  // coefficient channels named "A..." are not alpha
        }
        for (int i = 0; i < image->attribute_count; ++i)
            spec.attribute(image->attribute_keys[i], image->attribute_values[i]);
        if (std::strcmp(out->format_name(), "openexr") == 0) spec.attribute("compression", "zip");
        if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image->pixels) || !out->close()) {
            std::string e = out->geterror();
            return fail(error, error_size, e.empty() ? "OpenImageIO could not encode the image" : e);
        }
        out.reset();
        *bytes = static_cast<unsigned char*>(std::malloc(buffer.size() ? buffer.size() : 1));
        if (!*bytes) return fail(error, error_size, "out of memory");
        std::memcpy(*bytes, buffer.data(), buffer.size());
        *size = buffer.size();
        return 0;
    } catch (const std::exception& e) {
        return fail(error, error_size, e.what());
    }
}

extern "C" int ptmkit_oiio_read(const char* path, std::size_t max_values, ptmkit_oiio_image* image, char* error,
                                std::size_t error_size) {
    std::memset(image, 0, sizeof *image);
    try {
        if (const std::string problem = exrHeaderProblem(path); !problem.empty())
            return fail(error, error_size, problem);
        auto in = OIIO::ImageInput::open(path);
        if (!in) return fail(error, error_size, lastError(nullptr));
        const std::string implausible = implausibleSizes(*in, OIIO::Filesystem::file_size(path));
        if (!implausible.empty()) return fail(error, error_size, implausible);
        const OIIO::ImageSpec spec = in->spec();
        if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.depth != 1)
            return fail(error, error_size, "not a 2D image with at least one channel");
        const std::size_t values = std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels);
        if (values > max_values) return fail(error, error_size, "image too large (" + dimensions(spec) + ")");
        if (values * sizeof(float) > physicalMemory())
            return fail(error, error_size,
                        "the image (" + dimensions(spec) + ") needs " + megabytes(values * sizeof(float)) +
                            " as float, more than this machine's " + megabytes(physicalMemory()) + " of memory");
        FloatBuffer pixels(nullptr, &std::free);
        if (!readRows(*in, spec, pixels)) {
            const std::string e = in->geterror();
            return fail(error, error_size, e.empty() ? "out of memory" : e);
        }
        image->width = spec.width;
        image->height = spec.height;
        image->channels = spec.nchannels;
        image->pixels = pixels.release();
        image->channel_names = static_cast<char**>(std::calloc(std::size_t(spec.nchannels), sizeof(char*)));
        std::vector<std::pair<std::string, std::string>> attributes;
        for (const auto& p : spec.extra_attribs)
            if (p.type() == OIIO::TypeDesc::STRING) attributes.emplace_back(p.name().string(), p.get_string());
        image->attribute_keys = static_cast<char**>(std::calloc(attributes.size() + 1, sizeof(char*)));
        image->attribute_values = static_cast<char**>(std::calloc(attributes.size() + 1, sizeof(char*)));
        if (!image->channel_names || !image->attribute_keys || !image->attribute_values) {
            ptmkit_oiio_free_image(image);
            return fail(error, error_size, "out of memory");
        }
        for (int c = 0; c < spec.nchannels; ++c) image->channel_names[c] = duplicate(spec.channel_name(c));
        image->attribute_count = int(attributes.size());
        for (std::size_t i = 0; i < attributes.size(); ++i) {
            image->attribute_keys[i] = duplicate(attributes[i].first);
            image->attribute_values[i] = duplicate(attributes[i].second);
        }
        return 0;
    } catch (const std::exception& e) {
        ptmkit_oiio_free_image(image);
        return fail(error, error_size, e.what());
    }
}

extern "C" void ptmkit_oiio_free_image(ptmkit_oiio_image* image) {
    if (!image) return;
    if (image->channel_names)
        for (int c = 0; c < image->channels; ++c) std::free(image->channel_names[c]);
    for (int i = 0; i < image->attribute_count; ++i) {
        std::free(image->attribute_keys[i]);
        std::free(image->attribute_values[i]);
    }
    std::free(image->channel_names);
    std::free(image->attribute_keys);
    std::free(image->attribute_values);
    std::free(image->pixels);
    std::memset(image, 0, sizeof *image);
}

extern "C" void ptmkit_oiio_free_bytes(unsigned char* bytes) { std::free(bytes); }
