// SPDX-License-Identifier: Apache-2.0
#include "ptm/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <utility>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include "model/plane_memory.hpp"
#include "ptm/error.hpp"

namespace ptm {

Vec3 normalized(Vec3 v) {
    const double n = std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z);
    if (!std::isfinite(n) || n == 0.0) throw Error("light/normal vector must be finite and non-zero", {}, "direction");
    return {float(v.x / n), float(v.y / n), float(v.z / n)};
}

const char* fileFormatName(FileFormat f) {
    switch (f) {
        case FileFormat::Rgb:
            return "PTM_FORMAT_RGB";
        case FileFormat::Lrgb:
            return "PTM_FORMAT_LRGB";
        case FileFormat::Lum:
            return "PTM_FORMAT_LUM";
        case FileFormat::JpegRgb:
            return "PTM_FORMAT_JPEG_RGB";
        case FileFormat::JpegLrgb:
            return "PTM_FORMAT_JPEG_LRGB";
        case FileFormat::PtmLut:
            return "PTM_FORMAT_PTM_LUT";
        case FileFormat::PtmCLut:
            return "PTM_FORMAT_PTM_C_LUT";
        case FileFormat::JpegLsRgb:
            return "PTM_FORMAT_JPEGLS_RGB";
        case FileFormat::JpegLsLrgb:
            return "PTM_FORMAT_JPEGLS_LRGB";
        case FileFormat::Unknown:
            break;
    }
    return "unknown";
}

namespace detail {
namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
// Below this, the heap is as good (and a mapping per small PTM would waste address space).
constexpr std::size_t kMapAtLeast = 2 * kHugePage;
std::size_t mappedLength(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }
}  // namespace

void* allocatePlanes(std::size_t bytes) {
#ifdef __linux__
    if (bytes >= kMapAtLeast) {
        const std::size_t length = mappedLength(bytes);
        if (length < bytes) throw std::bad_alloc();
        // Over-map by one huge page and trim, so the block starts on a 2 MB boundary.
        void* raw = mmap(nullptr, length + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (raw == MAP_FAILED) throw std::bad_alloc();
        const auto start = reinterpret_cast<std::uintptr_t>(raw);
        const std::uintptr_t aligned = (start + kHugePage - 1) / kHugePage * kHugePage;
        if (aligned > start) munmap(raw, aligned - start);
        if (const std::size_t tail = kHugePage - (aligned - start); tail > 0)
            munmap(reinterpret_cast<void*>(aligned + length), tail);
        madvise(reinterpret_cast<void*>(aligned), length, MADV_HUGEPAGE);  // a hint: failure is harmless
        return reinterpret_cast<void*>(aligned);
    }
#endif
    void* p = std::calloc(bytes == 0 ? 1 : bytes, 1);  // zeroed, as mappings are
    if (!p) throw std::bad_alloc();
    return p;
}

void freePlanes(void* p, std::size_t bytes) noexcept {
#ifdef __linux__
    if (bytes >= kMapAtLeast) {
        munmap(p, mappedLength(bytes));
        return;
    }
#endif
    std::free(p);
}

}  // namespace detail

PlaneStorage::PlaneStorage(std::size_t count)
    : data_(count ? static_cast<float*>(detail::allocatePlanes(count * sizeof(float))) : nullptr), size_(count) {}

PlaneStorage::PlaneStorage(const PlaneStorage& other) : PlaneStorage(other.size_) {
    std::copy_n(other.data_, size_, data_);
}

PlaneStorage& PlaneStorage::operator=(const PlaneStorage& other) {
    if (this != &other) *this = PlaneStorage(other);
    return *this;
}

PlaneStorage::PlaneStorage(PlaneStorage&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}

PlaneStorage& PlaneStorage::operator=(PlaneStorage&& other) noexcept {
    if (this != &other) {
        if (data_) detail::freePlanes(data_, size_ * sizeof(float));
        data_ = std::exchange(other.data_, nullptr);
        size_ = std::exchange(other.size_, 0);
    }
    return *this;
}

PlaneStorage::~PlaneStorage() {
    if (data_) detail::freePlanes(data_, size_ * sizeof(float));
}

bool PlaneStorage::operator==(const PlaneStorage& other) const noexcept {
    return size_ == other.size_ && std::equal(begin(), end(), other.begin());
}

Ptm::Ptm(int width, int height, Kind kind) : width_(width), height_(height), kind_(kind) {
    if (width < 1 || height < 1 || width > kMaxDimension || height > kMaxDimension)
        throw Error("PTM size " + std::to_string(width) + "x" + std::to_string(height) + " is outside 1.." +
                        std::to_string(kMaxDimension),
                    {}, "size");
    // Zero from the allocator (see plane_memory.hpp): the pages are touched when first written.
    data_ = PlaneStorage(pixelCount() * std::size_t(planeCount(kind)));
}

CoeffView CoeffView::of(const Ptm& p) {
    CoeffView v;
    v.width = p.width();
    v.height = p.height();
    v.kind = p.kind();
    v.pixelStride = 1;
    v.rowStride = p.width();
    for (int i = 0; i < p.planes(); ++i) v.base[i] = p.plane(i);
    return v;
}

CoeffView CoeffView::interleaved(const float* data, int width, int height, Kind kind, int channels,
                                 std::ptrdiff_t rowStride, const int* order) {
    if (channels < planeCount(kind)) throw Error("interleaved buffer has too few channels", {}, "channels");
    CoeffView v;
    v.width = width;
    v.height = height;
    v.kind = kind;
    v.pixelStride = channels;
    v.rowStride = rowStride;
    for (int i = 0; i < planeCount(kind); ++i) v.base[i] = data + (order ? order[i] : i);
    return v;
}

Ptm toPtm(const CoeffView& v) {
    Ptm p(v.width, v.height, v.kind);
    for (int i = 0; i < p.planes(); ++i)
        for (int y = 0; y < v.height; ++y) {
            float* dst = p.plane(i) + std::size_t(y) * v.width;
            for (int x = 0; x < v.width; ++x) dst[x] = v.at(i, x, y);
        }
    return p;
}

Ptm crop(const Ptm& p, int x, int y, int w, int h) {
    if (w < 1 || h < 1 || x < 0 || y < 0 || x > p.width() - w || y > p.height() - h)
        throw Error("region " + std::to_string(w) + "x" + std::to_string(h) + "+" + std::to_string(x) + "+" +
                        std::to_string(y) + " is not inside the " + std::to_string(p.width()) + "x" +
                        std::to_string(p.height()) + " PTM",
                    {}, "crop");
    Ptm out(w, h, p.kind());
    for (int i = 0; i < p.planes(); ++i)
        for (int row = 0; row < h; ++row)
            std::copy_n(p.plane(i) + std::size_t(y + row) * p.width() + x, w, out.plane(i) + std::size_t(row) * w);
    out.file = p.file;
    out.attributes = p.attributes;
    return out;
}

Ptm lrgbToRgb(const Ptm& lrgb) {
    if (lrgb.kind() != Kind::Lrgb) throw Error("lrgbToRgb: the PTM is RGB already", {}, "kind");
    Ptm out(lrgb.width(), lrgb.height(), Kind::Rgb);
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 6; ++k) {
            const float* a = lrgb.plane(lrgbCoeffPlane(k));
            const float* colour = lrgb.plane(lrgbColourPlane(c));
            float* o = out.plane(rgbCoeffPlane(c, k));
            for (std::size_t i = 0; i < lrgb.pixelCount(); ++i) o[i] = colour[i] * a[i];
        }
    out.attributes = lrgb.attributes;
    return out;
}

}  // namespace ptm
