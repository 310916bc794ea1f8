// SPDX-License-Identifier: Apache-2.0
#include "ptm_test/jpeg.hpp"

#include <cstdio>  // before jpeglib.h, which uses size_t and FILE
#include <cstdlib>
#include <stdexcept>

#include <jpeglib.h>

namespace ptm::test {

std::vector<std::uint8_t> encodeJpeg(int w, int h, int components, std::span<const std::uint8_t> samples,
                                     const JpegParams& params) {
    if (components != 1 && components != 3) throw std::invalid_argument("encodeJpeg: components must be 1 or 3");
    if (samples.size() != std::size_t(w) * std::size_t(h) * std::size_t(components))
        throw std::invalid_argument("encodeJpeg: samples must be w * h * components bytes");
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    jpeg_compress_struct c{};
    jpeg_error_mgr err{};
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    jpeg_mem_dest(&c, &buffer, &size);
    c.image_width = JDIMENSION(w), c.image_height = JDIMENSION(h), c.input_components = components;
    c.in_color_space = components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, params.quality, TRUE);
    if (params.progressive) jpeg_simple_progression(&c);
    jpeg_start_compress(&c, TRUE);
    if (!params.appPayload.empty())
        jpeg_write_marker(&c, JPEG_APP0 + params.appMarker, params.appPayload.data(),
                          unsigned(params.appPayload.size()));
    for (int y = 0; y < h; ++y) {
        JSAMPROW row = const_cast<JSAMPLE*>(samples.data() + std::size_t(y) * std::size_t(w) * std::size_t(components));
        jpeg_write_scanlines(&c, &row, 1);
    }
    jpeg_finish_compress(&c);
    jpeg_destroy_compress(&c);
    std::vector<std::uint8_t> out(buffer, buffer + size);
    std::free(buffer);
    return out;
}

std::vector<std::uint8_t> exifApp1(int orientation) {
    return {'E',
            'x',
            'i',
            'f',
            0,
            0,  // EXIF header
            'I',
            'I',
            42,
            0,
            8,
            0,
            0,
            0,  // little-endian TIFF, IFD0 at offset 8
            1,
            0,  // one entry
            0x12,
            0x01,
            3,
            0,
            1,
            0,
            0,
            0,  // 0x0112 Orientation, SHORT x 1
            std::uint8_t(orientation),
            0,
            0,
            0,  // its value
            0,
            0,
            0,
            0};  // no next IFD
}

}  // namespace ptm::test
