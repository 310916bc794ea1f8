// SPDX-License-Identifier: Apache-2.0
// PNG photos through libpng: 8/16-bit gray or RGB (palettes expanded, alpha dropped), read to the
// end chunk with CRC errors and missing data fatal.
#include <png.h>

#include <cstdint>
#include <utility>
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

// libpng's read and info structs, freed however the reader's constructor or life ends.
struct PngState {
    png_structp png = nullptr;
    png_infop info = nullptr;
    PngState() = default;
    PngState(const PngState&) = delete;
    PngState& operator=(const PngState&) = delete;
    ~PngState() { png_destroy_read_struct(&png, &info, nullptr); }
};

// deflate's best case: one compressed byte stands for at most ~1032 bytes of data.
constexpr std::uint64_t maxDeflateRatio = 1032;

class PngReader : public ImageReader {
public:
    explicit PngReader(Input in) : in_(std::move(in)), file_(in_.file.get()) {
        const std::string& path = in_.path;
        path_ = path;
        std::uint8_t sig[8] = {};
        if (std::fread(sig, 1, 8, file_) != 8 || png_sig_cmp(sig, 0, 8)) throw ptm::Error("not a PNG file", path);
        state_.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &message_, pngError, pngWarning);
        state_.info = state_.png ? png_create_info_struct(state_.png) : nullptr;
        if (!state_.info) throw ptm::Error("not enough memory to start the PNG decoder", path);
        png_structp png = state_.png;
        png_infop info = state_.info;
        if (setjmp(png_jmpbuf(png))) fail();
        // A photo with a bad CRC or missing image data fails instead of being decoded partially
        // (libpng's defaults only warn for ancillary chunks and for "benign" errors).
        png_set_crc_action(png, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
        png_set_benign_errors(png, 0);
        png_init_io(png, file_);
        png_set_sig_bytes(png, 8);
        png_read_info(png, info);
        // The filtered rows the compressed data must inflate to (before any expansion).
        const std::uint64_t filtered =
            std::uint64_t(png_get_image_height(png, info)) * (1 + png_get_rowbytes(png, info));
        const int colour = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
        if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
        if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
        // Alpha dropped, including a palette's transparency (tRNS), which the expansion turns into alpha.
        if ((colour & PNG_COLOR_MASK_ALPHA) ||
            (colour == PNG_COLOR_TYPE_PALETTE && png_get_valid(png, info, PNG_INFO_tRNS)))
            png_set_strip_alpha(png);
        if (depth == 16) png_set_swap(png);  // PNG is big-endian; the samples are used in host (little-endian) order
        interlaced_ = png_get_interlace_type(png, info) != PNG_INTERLACE_NONE;
        if (interlaced_) png_set_interlace_handling(png);
        png_read_update_info(png, info);
        width_ = int(png_get_image_width(png, info)), height_ = int(png_get_image_height(png, info));
        channels_ = png_get_channels(png, info);
        type_ = png_get_bit_depth(png, info) == 16 ? ptm::SampleType::U16 : ptm::SampleType::U8;
        if (channels_ != 1 && channels_ != 3) throw ptm::Error("unsupported PNG channel layout", path);
        // Against the most the file's bytes can inflate to: a tiny file declaring a huge picture is
        // refused before any buffer for it (the interlaced picture, a caller's rows) is allocated.
        if (filtered / maxDeflateRatio > in_.size)
            throw ptm::Error("corrupt PNG: " + std::to_string(width_) + " x " + std::to_string(height_) +
                                 " pixels cannot be held in " + std::to_string(in_.size) + " bytes",
                             path);
    }
    bool interlaced() const { return interlaced_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        // Allocated before setjmp: a longjmp must not skip a destructor.
        std::vector<png_bytep> ptrs(interlaced_ ? static_cast<std::size_t>(height_) : 0);
        for (std::size_t y = 0; y < ptrs.size(); ++y) ptrs[y] = static_cast<png_bytep>(dst) + y * rowBytes();
        png_structp png = state_.png;
        if (setjmp(png_jmpbuf(png))) fail();
        if (interlaced_) {  // all passes at once: the caller asks for the whole image
            png_read_image(png, ptrs.data());
            next_ = height_;
        } else {
            for (int r = 0; r < rows; ++r)
                png_read_row(png, static_cast<png_bytep>(dst) + std::size_t(r) * rowBytes(), nullptr);
            next_ += rows;
        }
        // The rest of the file: the last IDAT's CRC and the end chunk.
        if (next_ == height_) png_read_end(png, nullptr);
    }

private:
    [[noreturn]] void fail() {
        // libpng's reader says only "Read Error" when the file ends early.
        if (std::feof(file_)) throw ptm::Error("corrupt PNG: truncated (the file ends before the image does)", path_);
        throw ptm::Error("corrupt PNG: " + message_, path_);
    }
    Input in_;
    std::FILE* file_;  // in_.file
    std::string message_;
    PngState state_;
    bool interlaced_ = false;
    int next_ = 0;
};

}  // namespace

std::unique_ptr<ImageReader> openPng(Input in) {
    auto r = std::make_unique<PngReader>(std::move(in));
    if (r->interlaced()) {
        const int h = r->height();
        return wholeImage(std::move(r), 1, h);  // the passes need the whole picture
    }
    return r;
}

}  // namespace ptm::photo_io::detail
