#include "image_load.hpp"

#include "ptm/format.hpp"

#include <jpeglib.h>
#include <jerror.h>
#include <png.h>
#ifdef PTMKIT_HAVE_TIFF
#include <tiffio.h>
#endif

#include <algorithm>
#include <bit>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "oiio_module.hpp"
#include "ptm/error.hpp"

namespace ptmkit {
namespace {

std::string lowerExtension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File openFile(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) throw ptm::Error(std::string("cannot open: ") + std::strerror(errno), path);
    return f;
}

// Rows served from a fully decoded buffer (orientation applied, interlaced PNG, OIIO fallback).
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

// ---- JPEG ------------------------------------------------------------------------------------
struct JpegError {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};
void jpegErrorExit(j_common_ptr cinfo) {
    auto* e = reinterpret_cast<JpegError*>(cinfo->err);
    (*cinfo->err->format_message)(cinfo, e->message);
    std::longjmp(e->jump, 1);
}
// Warnings (level -1) about the data — premature end, corrupt entropy data, bad markers — are
// errors for a photo: libjpeg would grey-fill the rest and a fit would use it silently. Only
// metadata oddities stay warnings; trace messages (level >= 0) are ignored.
void jpegMessage(j_common_ptr cinfo, int level) {
    if (level >= 0) return;
    const int code = cinfo->err->msg_code;
    if (code == JWRN_JFIF_MAJOR || code == JWRN_ADOBE_XFORM) return;
    jpegErrorExit(cinfo);
}

class JpegReader : public ImageReader {
public:
    explicit JpegReader(const std::string& path) : file_(openFile(path)) {
        path_ = path;
        cinfo_.err = jpeg_std_error(&err_.mgr);
        err_.mgr.error_exit = jpegErrorExit;
        err_.mgr.emit_message = jpegMessage;
        jpeg_create_decompress(&cinfo_);
        if (setjmp(err_.jump)) fail();
        jpeg_stdio_src(&cinfo_, file_.get());
        jpeg_save_markers(&cinfo_, JPEG_APP0 + 1, 0xffff);
        jpeg_read_header(&cinfo_, TRUE);
        for (auto* m = cinfo_.marker_list; m; m = m->next)
            if (m->marker == JPEG_APP0 + 1) orientation_ = std::max(orientation_, exifOrientation(m->data, m->data_length));
        if (cinfo_.jpeg_color_space == JCS_CMYK || cinfo_.jpeg_color_space == JCS_YCCK)
            throw ptm::Error("CMYK JPEG photos are not supported", path);
        cinfo_.out_color_space = cinfo_.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
        cinfo_.dct_method = JDCT_ISLOW;
        jpeg_start_decompress(&cinfo_);
        started_ = true;
        width_ = int(cinfo_.output_width), height_ = int(cinfo_.output_height), channels_ = cinfo_.output_components;
    }
    ~JpegReader() override { jpeg_destroy_decompress(&cinfo_); }
    int orientation() const { return orientation_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || int(cinfo_.output_scanline) + rows > height_) throw ptm::Error("read past the last row", path_);
        if (setjmp(err_.jump)) fail();
        auto* p = static_cast<JSAMPLE*>(dst);
        for (int r = 0; r < rows;) {
            JSAMPROW row[4];
            const int n = std::min(4, rows - r);
            for (int k = 0; k < n; ++k) row[k] = p + std::size_t(r + k) * rowBytes();
            r += int(jpeg_read_scanlines(&cinfo_, row, JDIMENSION(n)));
        }
        // Up to the end marker, so damage after the last row's data is reported as well.
        if (int(cinfo_.output_scanline) == height_) jpeg_finish_decompress(&cinfo_);
    }

private:
    [[noreturn]] void fail() { throw ptm::Error(std::string("corrupt JPEG: ") + err_.message, path_); }
    File file_;
    jpeg_decompress_struct cinfo_{};
    JpegError err_{};
    int orientation_ = 1;
    bool started_ = false;
};

// ---- PNG -------------------------------------------------------------------------------------
void pngError(png_structp png, png_const_charp msg) {
    auto* buf = static_cast<std::string*>(png_get_error_ptr(png));
    *buf = msg;
    png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

class PngReader : public ImageReader {
public:
    explicit PngReader(const std::string& path) : file_(openFile(path)) {
        path_ = path;
        std::uint8_t sig[8] = {};
        if (std::fread(sig, 1, 8, file_.get()) != 8 || png_sig_cmp(sig, 0, 8))
            throw ptm::Error("not a PNG file", path);
        png_ = png_create_read_struct(PNG_LIBPNG_VER_STRING, &message_, pngError, pngWarning);
        info_ = png_ ? png_create_info_struct(png_) : nullptr;
        if (!info_) throw ptm::Error("out of memory", path);
        if (setjmp(png_jmpbuf(png_))) fail();
        // A photo with a bad CRC or missing image data fails instead of being decoded partially
        // (libpng's defaults only warn for ancillary chunks and for "benign" errors).
        png_set_crc_action(png_, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
        png_set_benign_errors(png_, 0);
        png_init_io(png_, file_.get());
        png_set_sig_bytes(png_, 8);
        png_read_info(png_, info_);
        const int colour = png_get_color_type(png_, info_), depth = png_get_bit_depth(png_, info_);
        if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png_);
        if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png_);
        if (colour & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png_);
        if (depth == 16) png_set_swap(png_);  // PNG is big-endian; the samples are used in host (little-endian) order
        interlaced_ = png_get_interlace_type(png_, info_) != PNG_INTERLACE_NONE;
        if (interlaced_) png_set_interlace_handling(png_);
        png_read_update_info(png_, info_);
        width_ = int(png_get_image_width(png_, info_)), height_ = int(png_get_image_height(png_, info_));
        channels_ = png_get_channels(png_, info_);
        type_ = png_get_bit_depth(png_, info_) == 16 ? ptm::SampleType::U16 : ptm::SampleType::U8;
        if (channels_ != 1 && channels_ != 3) throw ptm::Error("unsupported PNG channel layout", path);
    }
    ~PngReader() override { png_destroy_read_struct(&png_, &info_, nullptr); }
    bool interlaced() const { return interlaced_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        // Allocated before setjmp: a longjmp must not skip a destructor.
        std::vector<png_bytep> ptrs(interlaced_ ? static_cast<std::size_t>(height_) : 0);
        for (std::size_t y = 0; y < ptrs.size(); ++y) ptrs[y] = static_cast<png_bytep>(dst) + y * rowBytes();
        if (setjmp(png_jmpbuf(png_))) fail();
        if (interlaced_) {  // all passes at once: the caller asks for the whole image
            png_read_image(png_, ptrs.data());
            next_ = height_;
        } else {
            for (int r = 0; r < rows; ++r) png_read_row(png_, static_cast<png_bytep>(dst) + std::size_t(r) * rowBytes(), nullptr);
            next_ += rows;
        }
        // The rest of the file: the last IDAT's CRC and the end chunk.
        if (next_ == height_) png_read_end(png_, nullptr);
    }

private:
    [[noreturn]] void fail() {
        // libpng's reader says only "Read Error" when the file ends early.
        if (std::feof(file_.get())) throw ptm::Error("corrupt PNG: truncated (the file ends before the image does)", path_);
        throw ptm::Error("corrupt PNG: " + message_, path_);
    }
    File file_;
    std::string message_;
    png_structp png_ = nullptr;
    png_infop info_ = nullptr;
    bool interlaced_ = false;
    int next_ = 0;
};

#ifdef PTMKIT_HAVE_TIFF
// ---- TIFF ------------------------------------------------------------------------------------
thread_local std::string tiffMessage;
void tiffError(const char* module, const char* fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    tiffMessage = (module ? std::string(module) + ": " : std::string()) + buf;
}
void tiffWarning(const char*, const char*, va_list) {}

class TiffReader : public ImageReader {
public:
    explicit TiffReader(const std::string& path) {
        path_ = path;
        TIFFSetErrorHandler(tiffError);
        TIFFSetWarningHandler(tiffWarning);
        tiffMessage.clear();
        tif_ = TIFFOpen(path.c_str(), "r");
        if (!tif_) throw ptm::Error("cannot read TIFF: " + tiffMessage, path);
        std::uint32_t w = 0, h = 0;
        std::uint16_t bits = 8, spp = 1, planar = PLANARCONFIG_CONTIG, format = SAMPLEFORMAT_UINT, photometric = 0;
        TIFFGetField(tif_, TIFFTAG_IMAGEWIDTH, &w);
        TIFFGetField(tif_, TIFFTAG_IMAGELENGTH, &h);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_BITSPERSAMPLE, &bits);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_SAMPLESPERPIXEL, &spp);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_PLANARCONFIG, &planar);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_SAMPLEFORMAT, &format);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_PHOTOMETRIC, &photometric);
        // TIFF and EXIF share the orientation codes (EXIF took them from TIFF).
        std::uint16_t orientation = ORIENTATION_TOPLEFT;
        TIFFGetFieldDefaulted(tif_, TIFFTAG_ORIENTATION, &orientation);
        orientation_ = orientation >= 1 && orientation <= 8 ? orientation : 1;
        if (bits != 8 && bits != 16 && !(bits == 32 && format == SAMPLEFORMAT_IEEEFP))
            throw ptm::Error(std::to_string(bits) + "-bit TIFF samples are not supported (8, 16, 32-bit float)", path);
        if (planar != PLANARCONFIG_CONTIG || TIFFIsTiled(tif_))
            throw ptm::Error("tiled or planar TIFF files are not supported (save as contiguous strips)", path);
        if (photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_RGB)
            throw ptm::Error("only grayscale and RGB TIFF photos are supported", path);
        if (w == 0 || h == 0 || w > 65536 || h > 65536) throw ptm::Error("bad TIFF size", path);
        width_ = int(w), height_ = int(h), fileSpp_ = spp;
        channels_ = photometric == PHOTOMETRIC_RGB ? 3 : 1;
        if (spp < channels_) throw ptm::Error("TIFF has fewer samples per pixel than its colour model needs", path);
        type_ = bits == 8 ? ptm::SampleType::U8 : bits == 16 ? ptm::SampleType::U16 : ptm::SampleType::F32;
        bytes_ = bits / 8;
        scan_.resize(std::size_t(TIFFScanlineSize(tif_)));
    }
    ~TiffReader() override { TIFFClose(tif_); }
    int orientation() const { return orientation_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        for (int r = 0; r < rows; ++r, ++next_) {
            if (TIFFReadScanline(tif_, scan_.data(), std::uint32_t(next_), 0) < 0)
                throw ptm::Error("corrupt TIFF at row " + std::to_string(next_) + ": " + tiffMessage, path_);
            auto* out = static_cast<std::uint8_t*>(dst) + std::size_t(r) * rowBytes();
            const std::size_t px = std::size_t(channels_) * bytes_, stride = std::size_t(fileSpp_) * bytes_;
            for (int x = 0; x < width_; ++x) std::memcpy(out + x * px, scan_.data() + x * stride, px);  // drops extra samples
        }
    }

private:
    TIFF* tif_ = nullptr;
    int fileSpp_ = 1, bytes_ = 1, next_ = 0, orientation_ = 1;
    std::vector<std::uint8_t> scan_;
};

#endif  // PTMKIT_HAVE_TIFF

// ---- PNM -------------------------------------------------------------------------------------
class PnmReader : public ImageReader {
public:
    explicit PnmReader(const std::string& path) : file_(openFile(path)) {
        path_ = path;
        char magic[3] = {};
        if (std::fread(magic, 1, 2, file_.get()) != 2 || magic[0] != 'P' || (magic[1] != '5' && magic[1] != '6'))
            throw ptm::Error("not a binary PGM/PPM file (P5/P6)", path);
        channels_ = magic[1] == '6' ? 3 : 1;
        const long w = number(), h = number(), maxval = number();
        if (w < 1 || h < 1 || w > 65536 || h > 65536 || maxval < 1 || maxval > 65535)
            throw ptm::Error("bad PNM header", path);
        std::fgetc(file_.get());  // the one whitespace before the samples
        width_ = int(w), height_ = int(h), maxval_ = int(maxval);
        type_ = maxval > 255 ? ptm::SampleType::U16 : ptm::SampleType::U8;
    }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        const std::size_t n = std::size_t(rows) * rowBytes();
        if (std::fread(dst, 1, n, file_.get()) != n) throw ptm::Error("truncated PNM data", path_);
        next_ += rows;
        const std::size_t samples = n / (type_ == ptm::SampleType::U16 ? 2 : 1);
        if (type_ == ptm::SampleType::U16) {
            auto* s = static_cast<std::uint8_t*>(dst);
            for (std::size_t i = 0; i < samples; ++i) {
                const std::uint32_t v = (std::uint32_t(s[2 * i]) << 8 | s[2 * i + 1]) * 65535u / std::uint32_t(maxval_);
                const std::uint16_t v16 = std::uint16_t(std::min<std::uint32_t>(v, 65535));
                std::memcpy(s + 2 * i, &v16, 2);
            }
        } else if (maxval_ != 255) {
            auto* s = static_cast<std::uint8_t*>(dst);
            for (std::size_t i = 0; i < samples; ++i) s[i] = std::uint8_t(std::min(255, s[i] * 255 / maxval_));
        }
    }

private:
    long number() {
        int c = std::fgetc(file_.get());
        while (c == '#' || std::isspace(c)) {
            if (c == '#')
                while (c != '\n' && c != EOF) c = std::fgetc(file_.get());
            c = std::fgetc(file_.get());
        }
        long v = 0;
        int digits = 0;
        while (c >= '0' && c <= '9' && digits < 7) v = v * 10 + (c - '0'), c = std::fgetc(file_.get()), ++digits;
        if (digits == 0) throw ptm::Error("bad PNM header", path_);
        std::ungetc(c, file_.get());
        return v;
    }
    File file_;
    int maxval_ = 255, next_ = 0;
};

// ---- PFM (what `ptmkit synth --map` and relight write for floats) --------------------------
// "PF" (RGB) or "Pf" (gray), width height, scale (negative = little-endian), rows bottom-up.
std::unique_ptr<ImageReader> readPfm(const std::string& path) {
    const std::vector<std::uint8_t> file = ptm::readFileBytes(path);
    std::size_t pos = 0;
    auto token = [&]() {
        while (pos < file.size() && std::isspace(file[pos])) ++pos;
        const std::size_t start = pos;
        while (pos < file.size() && !std::isspace(file[pos]) && pos - start < 32) ++pos;
        return std::string(file.begin() + long(start), file.begin() + long(pos));
    };
    const std::string magic = token();
    if (magic != "PF" && magic != "Pf") throw ptm::Error("not a PFM file (PF/Pf)", path);
    const std::string ws = token(), hs = token(), scale = token();
    char* end = nullptr;
    const long w = std::strtol(ws.c_str(), &end, 10);
    const bool wOk = *end == 0;
    const long h = std::strtol(hs.c_str(), &end, 10);
    const double sc = std::strtod(scale.c_str(), nullptr);
    if (!wOk || *end != 0 || w < 1 || h < 1 || w > 65536 || h > 65536 || sc == 0.0)
        throw ptm::Error("bad PFM header", path);
    ++pos;  // the single whitespace before the samples
    const int c = magic == "PF" ? 3 : 1;
    const std::size_t rowBytes = std::size_t(w) * std::size_t(c) * 4;
    if (pos > file.size() || (file.size() - pos) / rowBytes < std::size_t(h))
        throw ptm::Error("truncated PFM data", path);
    std::vector<std::uint8_t> bytes(rowBytes * std::size_t(h));
    const bool swap = (sc < 0) != (std::endian::native == std::endian::little);
    for (long y = 0; y < h; ++y) {
        std::uint8_t* dst = bytes.data() + std::size_t(h - 1 - y) * rowBytes;  // stored bottom-up
        std::memcpy(dst, file.data() + pos + std::size_t(y) * rowBytes, rowBytes);
        if (swap)
            for (std::size_t i = 0; i < rowBytes; i += 4) std::reverse(dst + i, dst + i + 4);
    }
    return std::make_unique<MemoryReader>(path, int(w), int(h), c, ptm::SampleType::F32, std::move(bytes));
}

std::unique_ptr<ImageReader> wholeImage(std::unique_ptr<ImageReader> r, int orientation) {
    std::vector<std::uint8_t> all(r->rowBytes() * std::size_t(r->height()));
    r->readRows(all.data(), r->height());
    int w = r->width(), h = r->height();
    const std::size_t px = r->rowBytes() / std::size_t(w);
    if (orientation > 1) all = applyOrientation(all, w, h, px, orientation);
    return std::make_unique<MemoryReader>(r->path(), w, h, r->channels(), r->type(), std::move(all));
}

std::uint32_t readU(const std::uint8_t* p, int n, bool le) {
    std::uint32_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint32_t(p[le ? i : n - 1 - i]) << (8 * i);
    return v;
}

}  // namespace

std::size_t ImageReader::rowBytes() const {
    return std::size_t(width_) * std::size_t(channels_) * (type_ == ptm::SampleType::U8 ? 1 : type_ == ptm::SampleType::U16 ? 2 : 4);
}

int exifOrientation(const std::uint8_t* d, std::size_t n) {
    if (n < 14 || std::memcmp(d, "Exif\0\0", 6) != 0) return 1;
    const std::uint8_t* t = d + 6;
    const std::size_t tn = n - 6;
    const bool le = t[0] == 'I' && t[1] == 'I';
    if (!le && !(t[0] == 'M' && t[1] == 'M')) return 1;
    const std::uint32_t ifd = readU(t + 4, 4, le);
    if (ifd + 2 > tn) return 1;
    const std::uint32_t count = readU(t + ifd, 2, le);
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::size_t e = ifd + 2 + std::size_t(i) * 12;
        if (e + 12 > tn) break;
        if (readU(t + e, 2, le) == 0x0112) {
            const std::uint32_t v = readU(t + e + 8, 2, le);
            return v >= 1 && v <= 8 ? int(v) : 1;
        }
    }
    return 1;
}

std::vector<std::uint8_t> applyOrientation(const std::vector<std::uint8_t>& src, int& width, int& height,
                                           std::size_t pb, int o) {
    const int w = width, h = height;
    const bool swap = o >= 5;
    const int ow = swap ? h : w, oh = swap ? w : h;
    std::vector<std::uint8_t> out(src.size());
    // For each output pixel (x, y), the stored pixel it shows (EXIF 0x0112 semantics).
    for (int y = 0; y < oh; ++y)
        for (int x = 0; x < ow; ++x) {
            int sx = x, sy = y;
            switch (o) {
            case 2: sx = w - 1 - x; break;
            case 3: sx = w - 1 - x, sy = h - 1 - y; break;
            case 4: sy = h - 1 - y; break;
            case 5: sx = y, sy = x; break;
            case 6: sx = y, sy = h - 1 - x; break;
            case 7: sx = w - 1 - y, sy = h - 1 - x; break;
            case 8: sx = w - 1 - y, sy = x; break;
            default: break;
            }
            std::memcpy(out.data() + (std::size_t(y) * ow + x) * pb, src.data() + (std::size_t(sy) * w + sx) * pb, pb);
        }
    width = ow, height = oh;
    return out;
}

namespace {
// Natural order: digit runs compare as numbers, so x.2 comes before x.10.
bool naturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
            const std::string da = a.substr(i, ie - i), db = b.substr(j, je - j);
            const std::size_t za = da.find_first_not_of('0'), zb = db.find_first_not_of('0');
            const std::string na = za == std::string::npos ? "" : da.substr(za), nb = zb == std::string::npos ? "" : db.substr(zb);
            if (na.size() != nb.size()) return na.size() < nb.size();
            if (na != nb) return na < nb;
            i = ie, j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i, ++j;
        }
    }
    return a.size() - i < b.size() - j;
}
}  // namespace

std::vector<std::string> listPhotos(const std::string& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) throw ptm::Error("not a folder", dir);
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        std::string lower = name;
        for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (e.is_regular_file(ec) && isPhotoFile(name) && lower.find("mask") == std::string::npos) names.push_back(name);
    }
    if (ec) throw ptm::Error("cannot list: " + ec.message(), dir);
    std::sort(names.begin(), names.end(), naturalLess);
    std::vector<std::string> out;
    for (const auto& n : names) out.push_back((std::filesystem::path(dir) / n).string());
    return out;
}

bool isPhotoFile(const std::string& path) {
    static const char* exts[] = {".jpg", ".jpeg", ".png", ".tif", ".tiff", ".pgm", ".ppm", ".pnm", ".exr", ".hdr"};
    const std::string e = lowerExtension(path);
    return std::any_of(std::begin(exts), std::end(exts), [&](const char* x) { return e == x; });
}

std::unique_ptr<ImageReader> openImage(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw ptm::Error("no such file", path);
    const std::string e = lowerExtension(path);
    if (e == ".jpg" || e == ".jpeg") {
        auto r = std::make_unique<JpegReader>(path);
        const int o = r->orientation();
        if (o > 1) return wholeImage(std::move(r), o);  // rotation needs the whole picture
        return r;
    }
    if (e == ".png") {
        auto r = std::make_unique<PngReader>(path);
        if (r->interlaced()) return wholeImage(std::move(r), 1);
        return r;
    }
#ifdef PTMKIT_HAVE_TIFF
    if (e == ".tif" || e == ".tiff") {
        auto r = std::make_unique<TiffReader>(path);
        const int o = r->orientation();
        if (o > 1) return wholeImage(std::move(r), o);
        return r;
    }
#endif
    if (e == ".pgm" || e == ".ppm" || e == ".pnm") return std::make_unique<PnmReader>(path);
    if (e == ".pfm") return readPfm(path);
    // Anything else through OpenImageIO, loaded only now.
    FloatImage f = oiio::readImage(path);
    if (f.channels < 1) throw ptm::Error("image has no channels", path);
    const int c = f.channels >= 3 ? 3 : 1;
    std::vector<std::uint8_t> bytes(std::size_t(f.width) * f.height * c * 4);
    auto* out = reinterpret_cast<float*>(bytes.data());
    for (std::size_t p = 0; p < std::size_t(f.width) * f.height; ++p)
        for (int k = 0; k < c; ++k) out[p * c + k] = f.pixels[p * f.channels + k];
    return std::make_unique<MemoryReader>(path, f.width, f.height, c, ptm::SampleType::F32, std::move(bytes));
}

ptm::ImageView Image::view() const {
    return ptm::ImageView::packed(bytes.data(), width, height, channels, type);
}

Image loadImage(const std::string& path) {
    auto r = openImage(path);
    Image im;
    im.width = r->width(), im.height = r->height(), im.channels = r->channels(), im.type = r->type();
    im.bytes.resize(r->rowBytes() * std::size_t(r->height()));
    r->readRows(im.bytes.data(), r->height());
    return im;
}

}  // namespace ptmkit
