// SPDX-License-Identifier: Apache-2.0
// TIFF photos through libtiff: contiguous strips of 8/16-bit or 32-bit float gray/RGB samples,
// the orientation tag applied; a short or damaged strip is an error naming its row.
#include "codecs.hpp"

#ifdef PTMKIT_HAVE_TIFF
#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sys/types.h>
#include <vector>

#include "ptm/error.hpp"

namespace ptm::photo_io::detail {
namespace {

thread_local std::string tiffMessage;
void tiffError(const char* module, const char* fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    tiffMessage = (module ? std::string(module) + ": " : std::string()) + buf;
}
void tiffWarning(const char*, const char*, va_list) {}

// libtiff reads the input's FILE* (a file or a buffer alike); the Input owns and closes it.
tsize_t tiffRead(thandle_t h, tdata_t buf, tsize_t n) {
    return tsize_t(std::fread(buf, 1, std::size_t(n), static_cast<Input*>(h)->file.get()));
}
tsize_t tiffWrite(thandle_t, tdata_t, tsize_t) { return 0; }
toff_t tiffSeek(thandle_t h, toff_t off, int whence) {
    std::FILE* f = static_cast<Input*>(h)->file.get();
    if (off > toff_t(std::numeric_limits<off_t>::max()) || fseeko(f, off_t(off), whence) != 0) return toff_t(-1);
    return toff_t(ftello(f));
}
int tiffClose(thandle_t) { return 0; }
toff_t tiffSize(thandle_t h) { return static_cast<Input*>(h)->size; }
int tiffMap(thandle_t, tdata_t*, toff_t*) { return 0; }
void tiffUnmap(thandle_t, tdata_t, toff_t) {}

struct TiffCloser {
    void operator()(TIFF* t) const { TIFFClose(t); }
};

class TiffReader : public ImageReader {
public:
    explicit TiffReader(Input in) : in_(std::make_unique<Input>(std::move(in))) {
        const std::string& path = in_->path;
        path_ = path;
        TIFFSetErrorHandler(tiffError);
        TIFFSetWarningHandler(tiffWarning);
        tiffMessage.clear();
#if TIFFLIB_VERSION >= 20221213  // libtiff 4.5: a cap on each of its own allocations
        // A directory entry may declare millions of values in a 160-byte file (found by fuzzing):
        // libtiff allocates what the file could hold, with room for its strip buffers.
        struct OptionsFree {
            void operator()(TIFFOpenOptions* o) const { TIFFOpenOptionsFree(o); }
        };
        const std::unique_ptr<TIFFOpenOptions, OptionsFree> options(TIFFOpenOptionsAlloc());
        TIFFOpenOptionsSetMaxSingleMemAlloc(
            options.get(), tmsize_t(std::min<std::uint64_t>((std::uint64_t(64) << 20) + 16 * in_->size,
                                                            std::uint64_t(std::numeric_limits<tmsize_t>::max()))));
        tiff_.reset(TIFFClientOpenExt(path.c_str(), "rm", in_.get(), tiffRead, tiffWrite, tiffSeek, tiffClose, tiffSize,
                                      tiffMap, tiffUnmap, options.get()));
#else
        tiff_.reset(TIFFClientOpen(path.c_str(), "rm", in_.get(), tiffRead, tiffWrite, tiffSeek, tiffClose, tiffSize,
                                   tiffMap, tiffUnmap));
#endif
        TIFF* tif = tiff_.get();
        if (!tif) throw ptm::Error("cannot read TIFF: " + tiffMessage, path);
        std::uint32_t w = 0, h = 0;
        std::uint16_t bits = 8, spp = 1, planar = PLANARCONFIG_CONTIG, format = SAMPLEFORMAT_UINT, photometric = 0;
        TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
        TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
        TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
        TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
        TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
        TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
        TIFFGetFieldDefaulted(tif, TIFFTAG_PHOTOMETRIC, &photometric);
        // TIFF and EXIF share the orientation codes (EXIF took them from TIFF).
        std::uint16_t orientation = ORIENTATION_TOPLEFT;
        TIFFGetFieldDefaulted(tif, TIFFTAG_ORIENTATION, &orientation);
        orientation_ = orientation >= 1 && orientation <= 8 ? orientation : 1;
        if (bits != 8 && bits != 16 && !(bits == 32 && format == SAMPLEFORMAT_IEEEFP))
            throw ptm::Error(std::to_string(bits) + "-bit TIFF samples are not supported (8, 16, 32-bit float)", path);
        if (planar != PLANARCONFIG_CONTIG || TIFFIsTiled(tif))
            throw ptm::Error("tiled or planar TIFF files are not supported (save as contiguous strips)", path);
        if (photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_RGB)
            throw ptm::Error("only grayscale and RGB TIFF photos are supported", path);
        if (w == 0 || h == 0 || w > 65536 || h > 65536) throw ptm::Error("bad TIFF size", path);
        width_ = int(w), height_ = int(h), fileSpp_ = spp;
        channels_ = photometric == PHOTOMETRIC_RGB ? 3 : 1;
        if (spp < channels_) throw ptm::Error("TIFF has fewer samples per pixel than its colour model needs", path);
        if (spp > 16) throw ptm::Error(std::to_string(spp) + " samples per pixel: not a photo", path);
        type_ = bits == 8 ? ptm::SampleType::U8 : bits == 16 ? ptm::SampleType::U16 : ptm::SampleType::F32;
        bytes_ = bits / 8;
        scan_.resize(std::size_t(TIFFScanlineSize(tif)));
    }
    int orientation() const { return orientation_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        for (int r = 0; r < rows; ++r, ++next_) {
            if (TIFFReadScanline(tiff_.get(), scan_.data(), std::uint32_t(next_), 0) < 0)
                throw ptm::Error("corrupt TIFF at row " + std::to_string(next_) + ": " + tiffMessage, path_);
            auto* out = static_cast<std::uint8_t*>(dst) + std::size_t(r) * rowBytes();
            const std::size_t px = std::size_t(channels_) * bytes_, stride = std::size_t(fileSpp_) * bytes_;
            for (int x = 0; x < width_; ++x)
                std::memcpy(out + x * px, scan_.data() + x * stride, px);  // drops extra samples
        }
    }

private:
    std::unique_ptr<Input> in_;               // on the heap: libtiff keeps its address
    std::unique_ptr<TIFF, TiffCloser> tiff_;  // after in_, which it reads until closed
    int fileSpp_ = 1, bytes_ = 1, next_ = 0, orientation_ = 1;
    std::vector<std::uint8_t> scan_;
};

}  // namespace

std::unique_ptr<ImageReader> openTiff(Input in) {
    auto r = std::make_unique<TiffReader>(std::move(in));
    const int o = r->orientation();
    if (o > 1) return wholeImage(std::move(r), o);
    return r;
}

}  // namespace ptm::photo_io::detail

#else

namespace ptm::photo_io::detail {
std::unique_ptr<ImageReader> openTiff(Input) { return nullptr; }  // left to the fallback opener
}  // namespace ptm::photo_io::detail

#endif  // PTMKIT_HAVE_TIFF
