// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file model.hpp
/// The PTM value type and the project's coefficient units.
///
/// Conventions (shared by every part of ptmkit, see docs/conventions.md):
///  - Light direction: unit vector, x to the image's right, y to the image's top, z toward the camera.
///  - Memory order: top row first (the .ptm file stores rows bottom-up; readers and writers flip).
///  - Float units: file value / 255. An LRGB pixel relights to rgb * L with rgb in [0,1] and
///    L ~= 1 for a fully lit matte pixel. File value a_i = (byte - bias_i) * scale_i.
///  - Colour order: RGB.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ptm {

/// A 3-vector (light directions, normals).
struct Vec3 {
    float x = 0, y = 0, z = 0;
};

/// Returns v / |v|; throws ptm::Error for a zero or non-finite vector.
Vec3 normalized(Vec3 v);

/// What each pixel holds.
enum class Kind {
    Lrgb,  ///< one luminance polynomial a0..a5 + unscaled colour R,G,B: 9 planes
    Rgb,   ///< one polynomial per colour channel: 18 planes (R a0..a5, G a0..a5, B a0..a5)
};

/// Number of coefficient planes of a kind (9 or 18).
constexpr int planeCount(Kind k) { return k == Kind::Lrgb ? 9 : 18; }

/// Plane indices. LRGB: a0..a5 are planes 0..5, colour R,G,B planes 6..8.
constexpr int lrgbCoeffPlane(int i) { return i; }
constexpr int lrgbColourPlane(int c) { return 6 + c; }
/// RGB: polynomial of channel c (0=R,1=G,2=B), coefficient i, is plane 6*c + i.
constexpr int rgbCoeffPlane(int c, int i) { return 6 * c + i; }

/// .ptm file formats (the names after "PTM_FORMAT_").
enum class FileFormat { Unknown, Rgb, Lrgb, Lum, JpegRgb, JpegLrgb, PtmLut, PtmCLut, JpegLsRgb, JpegLsLrgb };

/// "PTM_FORMAT_JPEG_LRGB" etc.
const char* fileFormatName(FileFormat f);

/// What a file said about itself, kept so a round trip can preserve it.
struct FileInfo {
    std::string version = "PTM_1.2";          ///< version line
    FileFormat format = FileFormat::Unknown;  ///< format line
    std::array<float, 6> scale{1, 1, 1, 1, 1, 1};
    std::array<int, 6> bias{0, 0, 0, 0, 0, 0};
    int jpegQuality = 0;          ///< JPEG variants only
    std::size_t headerBytes = 0;  ///< length of the text header
    std::size_t fileBytes = 0;    ///< size of the file read
};

/// Zeroed float memory for coefficient planes, owned (copyable and movable like a vector of
/// that size). Large blocks are aligned for huge pages and first touched by whoever fills them,
/// not by the constructor (core/src/model/plane_memory.hpp says why).
class PlaneStorage {
public:
    PlaneStorage() noexcept = default;
    /// `count` zero floats. Throws std::bad_alloc.
    explicit PlaneStorage(std::size_t count);
    PlaneStorage(const PlaneStorage& other);
    PlaneStorage& operator=(const PlaneStorage& other);
    PlaneStorage(PlaneStorage&& other) noexcept;
    PlaneStorage& operator=(PlaneStorage&& other) noexcept;
    ~PlaneStorage();

    std::size_t size() const noexcept { return size_; }
    bool empty() const noexcept { return size_ == 0; }
    float* data() noexcept { return data_; }
    const float* data() const noexcept { return data_; }
    float& operator[](std::size_t i) noexcept { return data_[i]; }
    float operator[](std::size_t i) const noexcept { return data_[i]; }
    float* begin() noexcept { return data_; }
    float* end() noexcept { return data_ + size_; }
    const float* begin() const noexcept { return data_; }
    const float* end() const noexcept { return data_ + size_; }
    /// Same size and the same values.
    bool operator==(const PlaneStorage& other) const noexcept;

private:
    float* data_ = nullptr;
    std::size_t size_ = 0;
};

/// A PTM image: width x height pixels, each holding planeCount(kind) float coefficients
/// in the project's float units. Storage is planar (one contiguous plane per coefficient,
/// rows top-first), which is what the SIMD loops of relighting and synthesis want.
class Ptm {
public:
    /// Plane storage: all planes, plane after plane.
    using Storage = PlaneStorage;

    Ptm() = default;
    /// Zero-initialised PTM. Throws ptm::Error when width/height are not in 1..kMaxDimension.
    Ptm(int width, int height, Kind kind);

    /// Largest width or height any reader or constructor accepts.
    static constexpr int kMaxDimension = 1 << 16;

    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    Kind kind() const noexcept { return kind_; }
    bool empty() const noexcept { return width_ == 0; }
    int planes() const noexcept { return planeCount(kind_); }
    std::size_t pixelCount() const noexcept { return std::size_t(width_) * std::size_t(height_); }

    float* plane(int p) noexcept { return data_.data() + std::size_t(p) * pixelCount(); }
    const float* plane(int p) const noexcept { return data_.data() + std::size_t(p) * pixelCount(); }
    /// Coefficient p of pixel (x, y), y = 0 the top row.
    float& at(int p, int x, int y) noexcept { return plane(p)[std::size_t(y) * width_ + x]; }
    float at(int p, int x, int y) const noexcept { return plane(p)[std::size_t(y) * width_ + x]; }

    /// All planes, plane after plane.
    Storage& data() noexcept { return data_; }
    const Storage& data() const noexcept { return data_; }

    /// What the file said (for PTMs that were read), or what a writer should prefer.
    FileInfo file;
    /// Free-form metadata (e.g. "ptm:colorspace" = "sRGB", "ptm:fitter" = ...).
    std::map<std::string, std::string> attributes;

private:
    int width_ = 0, height_ = 0;
    Kind kind_ = Kind::Lrgb;
    Storage data_;
};

/// A read-only view of coefficient planes with arbitrary strides, so glue layers can hand
/// interleaved buffers (cv::Mat CV_32FC(9), OIIO scanlines) to the core without a copy.
/// Plane p of pixel (x, y) is at base[p][y * rowStride + x * pixelStride].
struct CoeffView {
    int width = 0, height = 0;
    Kind kind = Kind::Lrgb;
    std::array<const float*, 18> base{};
    std::ptrdiff_t pixelStride = 1;  ///< in floats
    std::ptrdiff_t rowStride = 0;    ///< in floats

    /// The planar view of a Ptm.
    static CoeffView of(const Ptm& p);
    /// A view of an interleaved buffer: `channels` floats per pixel, in the order of `order`
    /// (order[p] = the channel that holds plane p), rows `rowStride` floats apart.
    static CoeffView interleaved(const float* data, int width, int height, Kind kind, int channels,
                                 std::ptrdiff_t rowStride, const int* order = nullptr);
    float at(int p, int x, int y) const noexcept { return base[p][y * rowStride + x * pixelStride]; }
};

/// Copies a view into a planar Ptm.
Ptm toPtm(const CoeffView& v);

/// The w x h region of `p` whose top-left pixel is (x, y), with the same kind, file info and
/// attributes. Throws ptm::Error when the region is empty or not inside `p`.
Ptm crop(const Ptm& p, int x, int y, int w, int h);

/// The RGB PTM with the same reflectance as the LRGB `lrgb`: each colour's polynomial is its
/// colour times the luminance polynomial (exact; the reverse has no exact answer). The attributes
/// are kept, the file info is not (it described the LRGB file). Throws ptm::Error for an RGB input.
Ptm lrgbToRgb(const Ptm& lrgb);

/// Unit conversion between file bytes and float coefficients, in one place.
namespace units {
/// Float coefficient from a stored byte of coefficient i: (byte - bias) * scale / 255.
inline float coeffFromByte(int byte, float scale, int bias) { return float(byte - bias) * scale * (1.0f / 255.0f); }
/// Colour (0..255 byte) to float.
inline float colourFromByte(int byte) { return float(byte) * (1.0f / 255.0f); }
}  // namespace units

}  // namespace ptm
