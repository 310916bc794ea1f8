// SPDX-License-Identifier: Apache-2.0
// The core's one libjpeg codec: grayscale planes of JPEG PTMs and the web format's RGB plane
// images (web/web_jpeg.cpp) through the same encoder and decoder, taking the component count;
// and the error manager every JPEG codec of the core installs (format/jpeg_errors.hpp: errors
// longjmp back, warnings are errors).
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

constexpr std::size_t kMessageSize = JMSG_LENGTH_MAX + 96;

// What a decode asks for: a grey plane (exactly one component, baseline, the size given) or an
// RGB image (three components, or one repeated), or only the size (width < 0).
struct DecodeRequest {
    int components = 1;
    int width = 0, height = 0;
    std::uint8_t* out = nullptr;
    int *gotWidth = nullptr, *gotHeight = nullptr;
};

// Only POD locals here: a longjmp out of libjpeg must not skip C++ destructors.
bool decodeImpl(const std::uint8_t* data, std::size_t size, const DecodeRequest& r, char* message) {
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
    bool ok = false;
    const bool grey = r.components == 1;
    if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK) {
        std::snprintf(message, kMessageSize, "JPEG stream holds no image");
    } else if (grey && cinfo.num_components != 1) {
        std::snprintf(message, kMessageSize, "JPEG stream has %d components (expected a grayscale plane)",
                      cinfo.num_components);
    } else if (!grey && cinfo.num_components != 3 && cinfo.num_components != 1) {
        std::snprintf(message, kMessageSize, "JPEG stream has %d components (expected 3)", cinfo.num_components);
    } else if (grey && (cinfo.progressive_mode || cinfo.arith_code || cinfo.data_precision != 8)) {
        // The size check in parsePtmHeader relies on baseline Huffman coding.
        std::snprintf(message, kMessageSize, "JPEG stream is not 8-bit sequential Huffman (baseline) coded");
    } else if (r.width < 0) {
        *r.gotWidth = int(cinfo.image_width);
        *r.gotHeight = int(cinfo.image_height);
        ok = true;
    } else if (int(cinfo.image_width) != r.width || int(cinfo.image_height) != r.height) {
        std::snprintf(message, kMessageSize, "JPEG stream is %ux%u, expected %dx%d", cinfo.image_width,
                      cinfo.image_height, r.width, r.height);
    } else {
        // An RGB request expands a grayscale JPEG to three equal channels.
        cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_RGB;
        cinfo.dct_method = JDCT_ISLOW;  // the fast IDCTs visibly change coefficients through prediction
        jpeg_start_decompress(&cinfo);
        const std::size_t rowBytes = std::size_t(r.width) * std::size_t(r.components);
        constexpr int kBatch = 16;
        JSAMPROW rows[kBatch];
        while (cinfo.output_scanline < cinfo.output_height) {
            const int first = int(cinfo.output_scanline);
            const int count = (r.height - first) < kBatch ? (r.height - first) : kBatch;
            for (int k = 0; k < count; ++k) rows[k] = r.out + std::size_t(first + k) * rowBytes;
            jpeg_read_scanlines(&cinfo, rows, JDIMENSION(count));
        }
        jpeg_finish_decompress(&cinfo);
        ok = true;
    }
    jpeg_destroy_decompress(&cinfo);
    return ok;
}

bool encodeImpl(const std::uint8_t* pixels, int width, int height, std::size_t rowStride, int components,
                const JpegEncoding& e, unsigned char** buffer, unsigned long* size, char* message) {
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
    cinfo.input_components = components;
    cinfo.in_color_space = components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&cinfo);
    if (e.flatStep > 0) {
        // One step for every frequency: the least squared error per byte (the standard tables
        // quantise high frequencies coarsely for the eye, which a coefficient plane does not have).
        unsigned int table[DCTSIZE2];
        for (unsigned int& t : table) t = unsigned(e.flatStep);
        jpeg_add_quant_table(&cinfo, 0, table, 100, TRUE);
    } else {
        jpeg_set_quality(&cinfo, e.quality, TRUE);
    }
    // Each channel of an RGB image is a plane of its own: no chroma subsampling (4:4:4), and the
    // luminance table for all three components (the chroma table is coarser, made for the eye,
    // and the colour transform spreads each plane's error over the three).
    for (int c = 0; c < cinfo.num_components; ++c) {
        cinfo.comp_info[c].h_samp_factor = 1;
        cinfo.comp_info[c].v_samp_factor = 1;
        cinfo.comp_info[c].quant_tbl_no = 0;
    }
    cinfo.optimize_coding = e.optimizeCoding ? TRUE : FALSE;  // still baseline; smaller files
    cinfo.dct_method = JDCT_ISLOW;
    jpeg_start_compress(&cinfo, TRUE);
    constexpr int kBatch = 16;
    JSAMPROW rows[kBatch];
    while (cinfo.next_scanline < cinfo.image_height) {
        const int first = int(cinfo.next_scanline);
        const int count = (height - first) < kBatch ? (height - first) : kBatch;
        for (int k = 0; k < count; ++k) rows[k] = const_cast<JSAMPROW>(pixels + std::size_t(first + k) * rowStride);
        jpeg_write_scanlines(&cinfo, rows, JDIMENSION(count));
    }
    jpeg_finish_compress(&cinfo);
    jpeg_destroy_compress(&cinfo);
    return true;
}

}  // namespace

std::vector<std::uint8_t> encodeJpeg(const std::uint8_t* pixels, int width, int height, std::size_t rowStride,
                                     int components, const JpegEncoding& encoding) {
    // A first buffer of about the raw size (libjpeg grows it if ever needed): no regrowth and copies.
    unsigned long size =
        static_cast<unsigned long>(std::size_t(width) * std::size_t(height) * std::size_t(components) + 4096);
    unsigned char* buffer = static_cast<unsigned char*>(std::malloc(size));
    if (!buffer) throw Error("out of memory", {}, "JPEG plane");
    char message[kMessageSize];
    const bool ok = encodeImpl(pixels, width, height, rowStride, components, encoding, &buffer, &size, message);
    // jpeg_mem_dest's buffer is malloc'ed (a grown one too), also when encoding failed half-way.
    const std::unique_ptr<unsigned char, decltype(&std::free)> owner(buffer, &std::free);
    if (!ok) throw Error(message, {}, "JPEG plane");
    return std::vector<std::uint8_t>(buffer, buffer + size);
}

void decodeJpeg(std::span<const std::uint8_t> stream, int components, int width, int height, std::uint8_t* out,
                const std::string& name, const std::string& what) {
    char message[kMessageSize];
    DecodeRequest r;
    r.components = components, r.width = width, r.height = height, r.out = out;
    if (!decodeImpl(stream.data(), stream.size(), r, message)) throw Error(message, name, what);
}

void jpegSize(std::span<const std::uint8_t> stream, int& width, int& height, const std::string& name,
              const std::string& what) {
    char message[kMessageSize];
    DecodeRequest r;
    r.components = 3, r.width = -1, r.gotWidth = &width, r.gotHeight = &height;
    if (!decodeImpl(stream.data(), stream.size(), r, message)) throw Error(message, name, what);
}

void decodeGrayJpeg(std::span<const std::uint8_t> stream, int width, int height, std::uint8_t* out,
                    const std::string& name, const std::string& what) {
    decodeJpeg(stream, 1, width, height, out, name, what);
}

std::vector<std::uint8_t> encodeGrayJpeg(const std::uint8_t* pixels, int width, int height, int quality, int flatStep) {
    return encodeJpeg(pixels, width, height, std::size_t(width), 1, JpegEncoding{quality, flatStep, true});
}

}  // namespace ptm::detail
