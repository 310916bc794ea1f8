// SPDX-License-Identifier: Apache-2.0
// libjpeg wrappers for the grayscale planes of JPEG PTMs, and the error manager every JPEG codec
// of the core installs (format/jpeg_errors.hpp: errors longjmp back, warnings are errors).
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <jpeglib.h>

#include "format/codec.hpp"
#include "format/jpeg_errors.hpp"
#include "ptm/error.hpp"

namespace ptm::detail {

extern "C" {
static void onJpegError(j_common_ptr cinfo) {
    auto* err = reinterpret_cast<JpegErrorManager*>(cinfo->err);
    (*cinfo->err->format_message)(cinfo, err->message);
    std::longjmp(err->jump, 1);
}
static void onJpegMessage(j_common_ptr cinfo, int level) {
    if (level < 0) onJpegError(cinfo);  // a warning: the data is corrupt
    // trace messages (level >= 0) are dropped: nothing is printed
}
}

void installJpegErrorManager(JpegErrorManager& err, j_common_ptr cinfo) {
    cinfo->err = jpeg_std_error(&err.pub);
    err.pub.error_exit = onJpegError;
    err.pub.emit_message = onJpegMessage;
    err.message[0] = '\0';
}

namespace {

constexpr std::size_t kMessageSize = JMSG_LENGTH_MAX + 64;

// Only POD locals here: a longjmp out of libjpeg must not skip C++ destructors.
bool decodeImpl(const std::uint8_t* data, std::size_t size, int width, int height, std::uint8_t* out, char* message) {
    jpeg_decompress_struct cinfo;
    JpegErrorManager err;
    std::memset(&cinfo, 0, sizeof cinfo);
    installJpegErrorManager(err, reinterpret_cast<j_common_ptr>(&cinfo));
    if (setjmp(err.jump)) {
        std::snprintf(message, kMessageSize, "corrupt JPEG stream: %s", err.message);
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    jpeg_create_decompress(&cinfo);
    jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
    if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK) {
        std::snprintf(message, kMessageSize, "JPEG stream holds no image");
    } else if (cinfo.num_components != 1) {
        std::snprintf(message, kMessageSize, "JPEG stream has %d components (expected a grayscale plane)",
                      cinfo.num_components);
    } else if (cinfo.progressive_mode || cinfo.arith_code || cinfo.data_precision != 8) {
        // The size check in parsePtmHeader relies on baseline Huffman coding.
        std::snprintf(message, kMessageSize, "JPEG stream is not 8-bit sequential Huffman (baseline) coded");
    } else if (int(cinfo.image_width) != width || int(cinfo.image_height) != height) {
        std::snprintf(message, kMessageSize, "JPEG stream is %ux%u, expected %dx%d", cinfo.image_width,
                      cinfo.image_height, width, height);
    } else {
        cinfo.out_color_space = JCS_GRAYSCALE;
        cinfo.dct_method = JDCT_ISLOW;  // the fast IDCTs visibly change coefficients through prediction
        jpeg_start_decompress(&cinfo);
        constexpr int kBatch = 16;
        JSAMPROW rows[kBatch];
        while (cinfo.output_scanline < cinfo.output_height) {
            const int first = int(cinfo.output_scanline);
            const int count = (height - first) < kBatch ? (height - first) : kBatch;
            for (int r = 0; r < count; ++r) rows[r] = out + std::size_t(first + r) * std::size_t(width);
            jpeg_read_scanlines(&cinfo, rows, JDIMENSION(count));
        }
        jpeg_finish_decompress(&cinfo);
        jpeg_destroy_decompress(&cinfo);
        return true;
    }
    jpeg_destroy_decompress(&cinfo);
    return false;
}

bool encodeImpl(const std::uint8_t* pixels, int width, int height, int quality, int flatStep, unsigned char** buffer,
                unsigned long* size, char* message) {
    jpeg_compress_struct cinfo;
    JpegErrorManager err;
    std::memset(&cinfo, 0, sizeof cinfo);
    installJpegErrorManager(err, reinterpret_cast<j_common_ptr>(&cinfo));
    if (setjmp(err.jump)) {
        std::snprintf(message, kMessageSize, "JPEG encoding failed: %s", err.message);
        jpeg_destroy_compress(&cinfo);
        return false;
    }
    jpeg_create_compress(&cinfo);
    jpeg_mem_dest(&cinfo, buffer, size);
    cinfo.image_width = JDIMENSION(width);
    cinfo.image_height = JDIMENSION(height);
    cinfo.input_components = 1;
    cinfo.in_color_space = JCS_GRAYSCALE;
    jpeg_set_defaults(&cinfo);
    if (flatStep > 0) {
        // One step for every frequency: the least squared error per byte (the standard tables
        // quantise high frequencies coarsely for the eye, which a coefficient plane does not have).
        unsigned int table[DCTSIZE2];
        for (unsigned int& t : table) t = unsigned(flatStep);
        jpeg_add_quant_table(&cinfo, 0, table, 100, TRUE);
    } else {
        jpeg_set_quality(&cinfo, quality, TRUE);
    }
    cinfo.optimize_coding = TRUE;  // still baseline; smaller files
    cinfo.dct_method = JDCT_ISLOW;
    jpeg_start_compress(&cinfo, TRUE);
    while (cinfo.next_scanline < cinfo.image_height) {
        JSAMPROW row = const_cast<JSAMPROW>(pixels + std::size_t(cinfo.next_scanline) * std::size_t(width));
        jpeg_write_scanlines(&cinfo, &row, 1);
    }
    jpeg_finish_compress(&cinfo);
    jpeg_destroy_compress(&cinfo);
    return true;
}

}  // namespace

void decodeGrayJpeg(std::span<const std::uint8_t> stream, int width, int height, std::uint8_t* out,
                    const std::string& name, const std::string& what) {
    char message[kMessageSize];
    if (!decodeImpl(stream.data(), stream.size(), width, height, out, message)) throw Error(message, name, what);
}

std::vector<std::uint8_t> encodeGrayJpeg(const std::uint8_t* pixels, int width, int height, int quality, int flatStep) {
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    char message[kMessageSize];
    const bool ok = encodeImpl(pixels, width, height, quality, flatStep, &buffer, &size, message);
    // jpeg_mem_dest allocates with malloc, also when encoding failed half-way.
    const std::unique_ptr<unsigned char, decltype(&std::free)> owner(buffer, &std::free);
    if (!ok) throw Error(message, {}, "JPEG plane");
    return std::vector<std::uint8_t>(buffer, buffer + size);
}

}  // namespace ptm::detail
