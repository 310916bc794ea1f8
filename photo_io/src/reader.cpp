// openImage: the codec chosen by extension; what the codecs share (files, whole-image readers).
#include "ptm/photo_io/reader.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>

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

std::unique_ptr<ImageReader> wholeImage(std::unique_ptr<ImageReader> r, int orientation) {
    std::vector<std::uint8_t> all(r->rowBytes() * std::size_t(r->height()));
    r->readRows(all.data(), r->height());
    int w = r->width(), h = r->height();
    const std::size_t px = r->rowBytes() / std::size_t(w);
    if (orientation > 1) all = applyOrientation(all, w, h, px, orientation);
    return memoryReader(r->path(), w, h, r->channels(), r->type(), std::move(all));
}

}  // namespace detail

std::size_t ImageReader::rowBytes() const {
    return std::size_t(width_) * std::size_t(channels_) * (type_ == ptm::SampleType::U8 ? 1 : type_ == ptm::SampleType::U16 ? 2 : 4);
}

std::unique_ptr<ImageReader> memoryReader(std::string path, int w, int h, int c, ptm::SampleType t,
                                          std::vector<std::uint8_t> bytes) {
    return std::make_unique<MemoryReader>(std::move(path), w, h, c, t, std::move(bytes));
}

void setFallbackOpener(FallbackOpener opener) { fallbackOpener = opener; }

std::unique_ptr<ImageReader> openImage(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw ptm::Error("no such file", path);
    const std::string e = lowerExtension(path);
    if (e == ".jpg" || e == ".jpeg") return detail::openJpeg(path);
    if (e == ".png") return detail::openPng(path);
    if (e == ".tif" || e == ".tiff")
        if (auto r = detail::openTiff(path)) return r;
    if (e == ".pgm" || e == ".ppm" || e == ".pnm") return detail::openPnm(path);
    if (e == ".pfm") return detail::openPfm(path);
    if (fallbackOpener)
        if (auto r = fallbackOpener(path)) return r;
    throw ptm::Error("unsupported photo format '" + e + "' (JPEG, PNG, TIFF, PGM/PPM, PFM)", path);
}

ptm::ImageView Image::view() const { return ptm::ImageView::packed(bytes.data(), width, height, channels, type); }

Image loadImage(const std::string& path) {
    auto r = openImage(path);
    Image im;
    im.width = r->width(), im.height = r->height(), im.channels = r->channels(), im.type = r->type();
    im.bytes.resize(r->rowBytes() * std::size_t(r->height()));
    r->readRows(im.bytes.data(), r->height());
    return im;
}

}  // namespace ptm::photo_io
