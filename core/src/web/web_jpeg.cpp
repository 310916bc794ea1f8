// SPDX-License-Identifier: Apache-2.0
// The web format's RGB plane JPEGs. Errors come back by longjmp (format/jpeg_errors.hpp): only
// POD locals live in the functions that call setjmp, so the longjmp skips no destructor.
#include "web/web_jpeg.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <jpeglib.h>

#include "format/jpeg_errors.hpp"
#include "ptm/error.hpp"

namespace ptm::detail {
namespace {

constexpr std::size_t kMessage = JMSG_LENGTH_MAX + 96;

// width/height < 0: only report the size (into *gotW, *gotH).
bool decodeImpl(const std::uint8_t* data, std::size_t size, int width, int height, std::uint8_t* out, int* gotW,
                int* gotH, char* message) {
    jpeg_decompress_struct cinfo;
    JpegErrorManager err;
    std::memset(&cinfo, 0, sizeof cinfo);
    installJpegErrorManager(err, reinterpret_cast<j_common_ptr>(&cinfo));
    if (setjmp(err.jump)) {
        std::snprintf(message, kMessage, "corrupt JPEG: %s", err.message);
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    jpeg_create_decompress(&cinfo);
    jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
    bool ok = false;
    if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK) {
        std::snprintf(message, kMessage, "JPEG holds no image");
    } else if (cinfo.num_components != 3 && cinfo.num_components != 1) {
        std::snprintf(message, kMessage, "JPEG has %d components (expected 3)", cinfo.num_components);
    } else if (width < 0) {
        *gotW = int(cinfo.image_width);
        *gotH = int(cinfo.image_height);
        ok = true;
    } else if (int(cinfo.image_width) != width || int(cinfo.image_height) != height) {
        std::snprintf(message, kMessage, "JPEG is %ux%u, expected %dx%d", cinfo.image_width, cinfo.image_height, width,
                      height);
    } else {
        cinfo.out_color_space = JCS_RGB;  // a grayscale JPEG is expanded to three equal channels
        cinfo.dct_method = JDCT_ISLOW;
        jpeg_start_decompress(&cinfo);
        while (cinfo.output_scanline < cinfo.output_height) {
            JSAMPROW row = out + std::size_t(cinfo.output_scanline) * std::size_t(width) * 3;
            jpeg_read_scanlines(&cinfo, &row, 1);
        }
        jpeg_finish_decompress(&cinfo);
        ok = true;
    }
    jpeg_destroy_decompress(&cinfo);
    return ok;
}

bool encodeImpl(const std::uint8_t* pixels, int width, int height, std::size_t rowStride, int quality,
                unsigned char** buffer, unsigned long* size, char* message) {
    jpeg_compress_struct cinfo;
    JpegErrorManager err;
    std::memset(&cinfo, 0, sizeof cinfo);
    installJpegErrorManager(err, reinterpret_cast<j_common_ptr>(&cinfo));
    if (setjmp(err.jump)) {
        std::snprintf(message, kMessage, "JPEG encoding failed: %s", err.message);
        jpeg_destroy_compress(&cinfo);
        return false;
    }
    jpeg_create_compress(&cinfo);
    jpeg_mem_dest(&cinfo, buffer, size);
    cinfo.image_width = JDIMENSION(width);
    cinfo.image_height = JDIMENSION(height);
    cinfo.input_components = 3;
    cinfo.in_color_space = JCS_RGB;
    jpeg_set_defaults(&cinfo);
    jpeg_set_quality(&cinfo, quality, TRUE);
    // Each channel is a plane of its own: no chroma subsampling (4:4:4), and the luminance
    // table for all three components (the chroma table is coarser, made for the eye, and the
    // colour transform spreads each plane's error over the three).
    for (int c = 0; c < 3; ++c) {
        cinfo.comp_info[c].h_samp_factor = 1;
        cinfo.comp_info[c].v_samp_factor = 1;
        cinfo.comp_info[c].quant_tbl_no = 0;
    }
    cinfo.dct_method = JDCT_ISLOW;
    jpeg_start_compress(&cinfo, TRUE);
    while (cinfo.next_scanline < cinfo.image_height) {
        JSAMPROW row = const_cast<JSAMPROW>(pixels + std::size_t(cinfo.next_scanline) * rowStride);
        jpeg_write_scanlines(&cinfo, &row, 1);
    }
    jpeg_finish_compress(&cinfo);
    jpeg_destroy_compress(&cinfo);
    return true;
}

}  // namespace

void decodeRgbJpeg(std::span<const std::uint8_t> stream, int width, int height, std::uint8_t* out,
                   const std::string& file) {
    char message[kMessage];
    if (!decodeImpl(stream.data(), stream.size(), width, height, out, nullptr, nullptr, message))
        throw Error(message, file);
}

void rgbJpegSize(std::span<const std::uint8_t> stream, int& width, int& height, const std::string& file) {
    char message[kMessage];
    if (!decodeImpl(stream.data(), stream.size(), -1, -1, nullptr, &width, &height, message))
        throw Error(message, file);
}

std::vector<std::uint8_t> encodeRgbJpeg(const std::uint8_t* pixels, int width, int height, std::size_t rowStride,
                                        int quality) {
    // A first buffer of the raw size (libjpeg grows it if ever needed): no regrowth and copies per image.
    unsigned long size = static_cast<unsigned long>(std::size_t(width) * std::size_t(height) * 3 + 4096);
    unsigned char* buffer = static_cast<unsigned char*>(std::malloc(size));
    if (!buffer) throw Error("out of memory", {}, "web plane JPEG");
    char message[kMessage];
    const bool ok = encodeImpl(pixels, width, height, rowStride, quality, &buffer, &size, message);
    const std::unique_ptr<unsigned char, decltype(&std::free)> owner(buffer, &std::free);
    if (!ok) throw Error(message, {}, "web plane JPEG");
    return std::vector<std::uint8_t>(buffer, buffer + size);
}

}  // namespace ptm::detail
