// SPDX-License-Identifier: Apache-2.0
// openImage: the codec chosen by extension; what the codecs share (files, whole-image readers).
#include "ptm/photo_io/reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <new>

#include "codecs.hpp"
#include "ptm/error.hpp"
#include "ptm/photo_io/exif.hpp"

namespace ptm::photo_io {
namespace {

FallbackOpener fallbackOpener = nullptr;

// Rows served from a fully decoded buffer (orientation applied, interlaced PNG, PFM, fallbacks).
class MemoryReader : public ImageReader {
public:
    MemoryReader(std::string path, int w, int h, int c, ptm::SampleType t, std::vector<std::uint8_t> data)
        : data_(std::move(data)) {
        path_ = std::move(path), width_ = w, height_ = h, channels_ = c, type_ = t;
    }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        std::memcpy(dst, data_.data() + std::size_t(next_) * rowBytes(), std::size_t(rows) * rowBytes());
        next_ += rows;
    }

private:
    std::vector<std::uint8_t> data_;
    int next_ = 0;
};

std::string lowerExtension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

}  // namespace

namespace detail {

File openFile(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) throw ptm::Error(std::string("cannot open: ") + std::strerror(errno), path);
    return f;
}

Input fileInput(const std::string& path) {
    Input in;
    in.path = path;
    in.file = openFile(path);
    std::error_code ec;
    in.size = std::filesystem::file_size(path, ec);
    if (ec) throw ptm::Error("cannot read: " + ec.message(), path);
    return in;
}

Input memoryInput(std::vector<std::uint8_t> bytes, std::string name) {
    Input in;
    in.path = std::move(name);
    in.size = bytes.size();
    in.bytes = std::make_unique<std::vector<std::uint8_t>>(std::move(bytes));
    // fmemopen may refuse a zero-length buffer; an empty input reads as /dev/null does.
    in.file.reset(in.size ? fmemopen(in.bytes->data(), in.size, "rb") : std::fopen("/dev/null", "rb"));
    if (!in.file) throw ptm::Error(std::string("cannot read from memory: ") + std::strerror(errno), in.path);
    return in;
}

std::vector<std::uint8_t> readAllRows(ImageReader& r, int band) {
    const std::size_t rowBytes = r.rowBytes();
    const int h = r.height();
    if (band <= 0)
        band = int(
            std::clamp<std::size_t>((std::size_t(4) << 20) / std::max<std::size_t>(rowBytes, 1), 1, std::size_t(h)));
    std::vector<std::uint8_t> all;
    try {
        for (int y = 0; y < h; y += band) {
            const int n = std::min(band, h - y);
            all.resize(std::size_t(y + n) * rowBytes);  // grows geometrically: amortised, at most twice the rows read
            r.readRows(all.data() + std::size_t(y) * rowBytes, n);
        }
    } catch (const std::bad_alloc&) {
        throw ptm::Error(std::to_string(r.width()) + " x " + std::to_string(h) + " photo (" +
                             std::to_string((rowBytes * std::size_t(h)) >> 20) + " MB decoded) does not fit in memory",
                         r.path());
    }
    return all;
}

std::unique_ptr<ImageReader> wholeImage(std::unique_ptr<ImageReader> r, int orientation, int band) {
    std::vector<std::uint8_t> all = readAllRows(*r, band);
    int w = r->width(), h = r->height();
    const std::size_t px = r->rowBytes() / std::size_t(w);
    if (orientation > 1) {
        try {
            all = applyOrientation(all, w, h, px, orientation);
        } catch (const std::bad_alloc&) {
            throw ptm::Error(
                "not enough memory to turn the " + std::to_string(w) + " x " + std::to_string(h) + " photo upright",
                r->path());
        }
    }
    return memoryReader(r->path(), w, h, r->channels(), r->type(), std::move(all));
}

}  // namespace detail

std::size_t ImageReader::rowBytes() const {
    return std::size_t(width_) * std::size_t(channels_) *
           (type_ == ptm::SampleType::U8    ? 1
            : type_ == ptm::SampleType::U16 ? 2
                                            : 4);
}

std::unique_ptr<ImageReader> memoryReader(std::string path, int w, int h, int c, ptm::SampleType t,
                                          std::vector<std::uint8_t> bytes) {
    return std::make_unique<MemoryReader>(std::move(path), w, h, c, t, std::move(bytes));
}

void setFallbackOpener(FallbackOpener opener) { fallbackOpener = opener; }

namespace {

// The codec for an extension (lower case, with its dot), reading what `input` opens; null when this
// library has none for it.
std::unique_ptr<ImageReader> openByExtension(const std::string& e, const std::function<detail::Input()>& input) {
    if (e == ".jpg" || e == ".jpeg") return detail::openJpeg(input());
    if (e == ".png") return detail::openPng(input());
    if (e == ".tif" || e == ".tiff")
        if (auto r = detail::openTiff(input())) return r;
    if (e == ".pgm" || e == ".ppm" || e == ".pnm") return detail::openPnm(input());
    if (e == ".pfm") return detail::openPfm(input());
    return nullptr;
}

[[noreturn]] void unsupported(const std::string& e, const std::string& path) {
    throw ptm::Error("unsupported photo format '" + e + "' (JPEG, PNG, TIFF, PGM/PPM, PFM)", path);
}

}  // namespace

std::unique_ptr<ImageReader> openImage(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw ptm::Error("no such file", path);
    const std::string e = lowerExtension(path);
    if (auto r = openByExtension(e, [&] { return detail::fileInput(path); })) return r;
    if (fallbackOpener)
        if (auto r = fallbackOpener(path)) return r;
    unsupported(e, path);
}

std::unique_ptr<ImageReader> openImageBytes(std::vector<std::uint8_t> bytes, const std::string& name) {
    const std::string e = lowerExtension(name);
    if (auto r = openByExtension(e, [&] { return detail::memoryInput(std::move(bytes), name); })) return r;
    unsupported(e, name);
}

ptm::ImageView Image::view() const { return ptm::ImageView::packed(bytes.data(), width, height, channels, type); }

Image loadImage(const std::string& path) {
    auto r = openImage(path);
    Image im;
    im.width = r->width(), im.height = r->height(), im.channels = r->channels(), im.type = r->type();
    im.bytes = detail::readAllRows(*r);
    return im;
}

}  // namespace ptm::photo_io
