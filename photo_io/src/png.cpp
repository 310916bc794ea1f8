// PNG photos through libpng: 8/16-bit gray or RGB (palettes expanded, alpha dropped), read to the
// end chunk with CRC errors and missing data fatal.
#include <png.h>

#include <cstdint>
#include <vector>

#include "codecs.hpp"
#include "ptm/error.hpp"

namespace ptm::photo_io::detail {
namespace {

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

}  // namespace

std::unique_ptr<ImageReader> openPng(const std::string& path) {
    auto r = std::make_unique<PngReader>(path);
    if (r->interlaced()) return wholeImage(std::move(r), 1);
    return r;
}

}  // namespace ptm::photo_io::detail
