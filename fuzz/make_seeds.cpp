// SPDX-License-Identifier: Apache-2.0
// Writes the fuzzers' seed corpora into OUT/<target>/: small valid files of every variant each
// reader decodes, generated here, and small files made from the real test data (DATA, i.e.
// $PTMKIT_TEST_DATA: tablet1.ptm and vase.rti cropped, a capture photo cropped and re-encoded in
// every codec and layout photo_io reads), so nothing derived from that data is committed.
#include <cstddef>
#include <cstdio>
#include <cstring>

#include <png.h>
#include <tiffio.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/photo_io/reader.hpp"
#include "ptm/rti.hpp"
#include "ptm_test/jpeg.hpp"
#ifdef PTMKIT_FUZZ_WITH_OIIO
#include "ptm/coeff_image.hpp"
#include "ptmkit_oiio_bridge.h"
#endif

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

namespace {

fs::path out;
void put(const std::string& target, const std::string& name, const Bytes& bytes) {
    fs::create_directories(out / target);
    ptm::writeFileAtomically((out / target / name).string(), bytes);
    if (target == "fuzz_read_ptm" || target == "fuzz_read_rti")
        put("fuzz_oiio_plugin", name, bytes);  // the plugin reads both
}
Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }

// ---- .ptm and .rti
void ptmSeeds(const fs::path& data) {
    for (const auto& f : ptm::test::sampleFiles()) put("fuzz_read_ptm", f.name, f.bytes);
    const fs::path tablet = data / "ptm" / "tablet1.ptm";
    if (fs::exists(tablet)) {  // the real tablet, cropped, in its own format (JPEG LRGB) and raw
        const ptm::Ptm crop = ptm::crop(ptm::readPtm(tablet.string()), 240, 240, 16, 12);
        ptm::WriteParams o;
        o.format = ptm::FileFormat::JpegLrgb;
        put("fuzz_read_ptm", "tablet1_crop_jpeg.ptm", ptm::encodePtm(crop, o));
        put("fuzz_read_ptm", "tablet1_crop_raw.ptm", ptm::encodePtm(crop));
    }
}

void rtiSeeds(const fs::path& data) {
    for (const int terms : {1, 4, 9})
        put("fuzz_read_rti", "generated_" + std::to_string(terms) + ".rti", ptm::test::rtiFile(5, 3, terms));
    put("fuzz_read_rti", "comments_crlf.rti", ptm::test::rtiFile(4, 2, 4, "#HSH1.2\r\n# a comment\r\n"));
    const fs::path vase = data / "rti" / "vase.rti";
    if (fs::exists(vase)) {  // the real vase, a 12 x 8 crop of its middle
        const ptm::Rti rti = ptm::readRti(vase.string());
        ptm::Rti crop = rti;
        crop.width = 12, crop.height = 8;
        crop.coeffs.clear();
        for (int b = 0; b < rti.bands; ++b)
            for (int t = 0; t < rti.terms; ++t)
                for (int y = 0; y < crop.height; ++y)
                    for (int x = 0; x < crop.width; ++x)
                        crop.coeffs.push_back(rti.at(b, t, rti.width / 2 + x, rti.height / 2 + y));
        put("fuzz_read_rti", "vase_crop.rti", ptm::encodeRti(crop));
        ptm::Rti gray = crop;  // one band
        gray.bands = 1;
        gray.coeffs.resize(crop.pixelCount() * std::size_t(crop.terms));
        put("fuzz_read_rti", "vase_crop_gray.rti", ptm::encodeRti(gray));
    }
}

// ---- .lp: every form parseLp accepts
void lpSeeds() {
    std::vector<ptm::LightEntry> lights;
    for (int i = 0; i < 6; ++i)
        lights.push_back(
            {"IMG_" + std::to_string(i) + ".jpg", "", ptm::normalized({0.1f * float(i) - 0.3f, 0.2f, 0.8f})});
    put("fuzz_parse_lp", "formatted.lp", text(ptm::formatLp(lights)));
    put("fuzz_parse_lp", "windows.lp",
        text("\xEF\xBB\xBF"
             "3\r\nC:\\shoot\\jpeg exports\\IMG 1.JPG\t0,5 0,1 0,86\r\n\r\nIMG_2.JPG -0.5 0.1 0.86\r\n"
             "IMG_3.JPG 0 0 1\r\n"));
    put("fuzz_parse_lp", "exponents.lp", text("2\na.png 1e-1 -2.5E-1 9.6e-01\nb.png 0 .5 .866\n"));
}

// ---- photos: a crop of a real capture (or a generated gradient) in every codec and layout
struct Picture {
    int w = 0, h = 0, c = 3;
    Bytes rgb8;  // w*h*c
};

Picture picture(const fs::path& data) {
    Picture p;
    p.w = 24, p.h = 16;
    const fs::path capture = data / "captures" / "chrome" / "chrome.0.png";
    if (fs::exists(capture)) {
        const auto im = ptm::photo_io::loadImage(capture.string());
        if (im.type == ptm::SampleType::U8 && im.channels == 3 && im.width >= 256 + p.w && im.height >= 160 + p.h) {
            for (int y = 0; y < p.h; ++y) {
                const std::uint8_t* row = im.bytes.data() + (std::size_t(160 + y) * im.width + 256) * 3;
                p.rgb8.insert(p.rgb8.end(), row, row + p.w * 3);
            }
            return p;
        }
    }
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x)
            for (int k = 0; k < 3; ++k) p.rgb8.push_back(std::uint8_t(x * 10 + y * 7 * k));
    return p;
}

Bytes gray8(const Picture& p) {
    Bytes g;
    for (std::size_t i = 0; i < p.rgb8.size(); i += 3)
        g.push_back(std::uint8_t((p.rgb8[i] * 3 + p.rgb8[i + 1] * 6 + p.rgb8[i + 2]) / 10));
    return g;
}

// A PNG through libpng's writer: colour type, 8 or 16 bits, interlaced or not; palette files get
// a 16-colour palette with a transparency chunk.
Bytes png(const Picture& p, int colour, int depth, bool interlace) {
    Bytes outBytes;
    png_structp w = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(w);
    if (setjmp(png_jmpbuf(w))) throw ptm::Error("PNG seed encoder failed");
    png_set_write_fn(
        w, &outBytes,
        [](png_structp s, png_bytep d, png_size_t n) {
            auto* v = static_cast<Bytes*>(png_get_io_ptr(s));
            v->insert(v->end(), d, d + n);
        },
        nullptr);
    png_set_IHDR(w, info, png_uint_32(p.w), png_uint_32(p.h), depth, colour,
                 interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    const int channels = colour == PNG_COLOR_TYPE_RGB          ? 3
                         : colour == PNG_COLOR_TYPE_RGB_ALPHA  ? 4
                         : colour == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                                                               : 1;
    if (colour == PNG_COLOR_TYPE_PALETTE) {
        png_color palette[16];
        png_byte alpha[16];
        for (int i = 0; i < 16; ++i)
            palette[i] = {png_byte(i * 16), png_byte(255 - i * 16), png_byte(i * 8)}, alpha[i] = png_byte(i * 17);
        png_set_PLTE(w, info, palette, 16);
        png_set_tRNS(w, info, alpha, 16, nullptr);
    }
    png_write_info(w, info);
    if (depth == 16) png_set_swap(w);
    const Bytes g = gray8(p);
    std::vector<Bytes> rows(std::size_t(p.h));
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x)
            for (int k = 0; k < channels; ++k) {
                const std::size_t i = std::size_t(y) * p.w + x;
                const std::uint8_t v = colour == PNG_COLOR_TYPE_PALETTE ? std::uint8_t(g[i] >> 4)
                                       : channels >= 3 && k < 3         ? p.rgb8[i * 3 + std::size_t(k)]
                                       : k == 0                         ? g[i]
                                                                        : std::uint8_t(200);
                rows[std::size_t(y)].push_back(v);
                if (depth == 16) rows[std::size_t(y)].push_back(std::uint8_t(v ^ 0x5a));
            }
    std::vector<png_bytep> ptrs;
    for (auto& r : rows) ptrs.push_back(r.data());
    png_write_image(w, ptrs.data());
    png_write_end(w, info);
    png_destroy_write_struct(&w, &info);
    return outBytes;
}

Bytes jpeg(const Picture& p, bool gray, bool progressive, int orientation) {
    ptm::test::JpegParams params{.quality = 80, .progressive = progressive};
    if (orientation > 1) params.appPayload = ptm::test::exifApp1(orientation);
    return gray ? ptm::test::encodeJpeg(p.w, p.h, 1, gray8(p), params)
                : ptm::test::encodeJpeg(p.w, p.h, 3, p.rgb8, params);
}

// A TIFF written straight into the corpus folder: 8/16-bit or float, gray or RGB, an orientation.
void tiff(const Picture& p, const std::string& name, int bits, bool rgb, int orientation, int compression) {
    fs::create_directories(out / "fuzz_photo_tiff");
    const fs::path path = out / "fuzz_photo_tiff" / name;
    TIFF* t = TIFFOpen(path.c_str(), "w");
    if (!t) throw ptm::Error("cannot write", path.string());
    const int spp = rgb ? 3 : 1;
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, p.w);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, p.h);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, bits);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, spp);
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, bits == 32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, rgb ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_ORIENTATION, orientation);
    TIFFSetField(t, TIFFTAG_COMPRESSION, compression);
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 4);
    const Bytes g = gray8(p);
    for (int y = 0; y < p.h; ++y) {
        Bytes row;
        for (int x = 0; x < p.w; ++x)
            for (int k = 0; k < spp; ++k) {
                const std::uint8_t v =
                    rgb ? p.rgb8[(std::size_t(y) * p.w + x) * 3 + std::size_t(k)] : g[std::size_t(y) * p.w + x];
                if (bits == 8)
                    row.push_back(v);
                else if (bits == 16)
                    row.push_back(v), row.push_back(v);
                else {
                    const float f = float(v) / 255.0f;
                    std::uint8_t b[4];
                    std::memcpy(b, &f, 4);
                    row.insert(row.end(), b, b + 4);
                }
            }
        TIFFWriteScanline(t, row.data(), std::uint32_t(y), 0);
    }
    TIFFClose(t);
}

Bytes pnm(const Picture& p, bool rgb, int maxval) {
    std::string header = std::string(rgb ? "P6" : "P5") + "\n# seed\n" + std::to_string(p.w) + " " +
                         std::to_string(p.h) + "\n" + std::to_string(maxval) + "\n";
    Bytes b = text(header);
    const Bytes g = gray8(p);
    for (const std::uint8_t v : rgb ? p.rgb8 : g) {
        const unsigned s = unsigned(v) * unsigned(maxval) / 255u;
        if (maxval > 255) b.push_back(std::uint8_t(s >> 8));
        b.push_back(std::uint8_t(s));
    }
    return b;
}

Bytes pfm(const Picture& p, bool rgb, bool littleEndian) {
    Bytes b = text(std::string(rgb ? "PF" : "Pf") + "\n" + std::to_string(p.w) + " " + std::to_string(p.h) + "\n" +
                   (littleEndian ? "-1.0" : "1.0") + "\n");
    const Bytes g = gray8(p);
    for (const std::uint8_t v : rgb ? p.rgb8 : g) {
        const float f = float(v) / 255.0f;
        std::uint8_t x[4];
        std::memcpy(x, &f, 4);
        if (!littleEndian) std::swap(x[0], x[3]), std::swap(x[1], x[2]);
        b.insert(b.end(), x, x + 4);
    }
    return b;
}

void photoSeeds(const fs::path& data) {
    const Picture p = picture(data);
    put("fuzz_photo_png", "rgb8.png", png(p, PNG_COLOR_TYPE_RGB, 8, false));
    put("fuzz_photo_png", "rgb8_interlaced.png", png(p, PNG_COLOR_TYPE_RGB, 8, true));
    put("fuzz_photo_png", "gray16.png", png(p, PNG_COLOR_TYPE_GRAY, 16, false));
    put("fuzz_photo_png", "gray4.png", png(p, PNG_COLOR_TYPE_GRAY, 4, true));
    put("fuzz_photo_png", "rgba8.png", png(p, PNG_COLOR_TYPE_RGB_ALPHA, 8, false));
    put("fuzz_photo_png", "palette_trns.png", png(p, PNG_COLOR_TYPE_PALETTE, 4, false));
    put("fuzz_photo_jpeg", "rgb.jpg", jpeg(p, false, false, 1));
    put("fuzz_photo_jpeg", "gray_rotated.jpg", jpeg(p, true, false, 6));
    put("fuzz_photo_jpeg", "progressive_rotated.jpg", jpeg(p, false, true, 8));
    tiff(p, "rgb8.tif", 8, true, ORIENTATION_TOPLEFT, COMPRESSION_NONE);
    tiff(p, "gray16_rotated.tif", 16, false, ORIENTATION_RIGHTTOP, COMPRESSION_LZW);
    tiff(p, "float_rgb_bottom.tif", 32, true, ORIENTATION_BOTLEFT, COMPRESSION_ADOBE_DEFLATE);
    tiff(p, "rgb8_packbits.tif", 8, true, ORIENTATION_TOPLEFT, COMPRESSION_PACKBITS);
    put("fuzz_photo_pnm", "rgb8.ppm", pnm(p, true, 255));
    put("fuzz_photo_pnm", "gray_maxval1000.ppm", pnm(p, false, 1000));
    put("fuzz_photo_pnm", "gray_maxval15.ppm", pnm(p, false, 15));
    put("fuzz_photo_pfm", "rgb_le.pfm", pfm(p, true, true));
    put("fuzz_photo_pfm", "gray_be.pfm", pfm(p, false, false));
}

#ifdef PTMKIT_FUZZ_WITH_OIIO
// ---- coefficient images, encoded by the tool's own OpenImageIO bridge
void coeffImage(const std::string& name, int w, int h, std::vector<std::string> names, std::vector<float> pixels) {
    std::vector<char*> cnames;
    for (auto& n : names) cnames.push_back(n.data());
    ptmkit_oiio_image img{w, h, int(names.size()), pixels.data(), cnames.data(), 0, nullptr, nullptr};
    unsigned char* bytes = nullptr;
    std::size_t size = 0;
    char error[512];
    if (ptmkit_oiio_encode(name.c_str(), &img, &bytes, &size, error, sizeof error) != 0) throw ptm::Error(error, name);
    put("fuzz_coeff_image", name, Bytes(bytes, bytes + size));
    ptmkit_oiio_free_bytes(bytes);
}

// A PTM as a coefficient image: its planes interleaved, named as the plugin and the tool name them.
void ptmCoeffImage(const std::string& name, const ptm::Ptm& p) {
    std::vector<float> px(p.pixelCount() * std::size_t(p.planes()));
    ptm::interleaveRows(p, 0, p.height(), px.data(), std::ptrdiff_t(p.width()) * p.planes());
    coeffImage(name, p.width(), p.height(), ptm::coeffChannelNames(p.kind()), px);
}

void coeffSeeds(const fs::path& data) {
    ptmCoeffImage("smooth_lrgb.exr", ptm::test::smoothPtm(8, 6, ptm::PtmFormat::Lrgb));
    ptmCoeffImage("smooth_rgb.tif", ptm::test::smoothPtm(6, 4, ptm::PtmFormat::Rgb));
    const fs::path tablet = data / "ptm" / "tablet1.ptm";
    if (fs::exists(tablet))
        ptmCoeffImage("tablet1_crop.exr", ptm::crop(ptm::readPtm(tablet.string()), 240, 240, 12, 8));
    const ptm::Rti rti = ptm::decodeRti(ptm::test::rtiFile(4, 3, 4));
    std::vector<float> px(rti.coeffs.size());
    ptm::interleavePlanarRows(rti.coeffs.data(), rti.bands * rti.terms, rti.width, rti.height, 0, rti.height, px.data(),
                              std::ptrdiff_t(rti.width) * rti.bands * rti.terms);
    coeffImage("hsh4.exr", rti.width, rti.height, ptm::rtiChannelNames(rti.bands, rti.terms), px);
}
#endif

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr,
                     "usage: %s OUT DATA   (writes OUT/<target>/ seeds; DATA: the real test data, may be absent)\n",
                     argv[0]);
        return 2;
    }
    out = argv[1];
    const fs::path data = argv[2];
    if (!fs::is_directory(data)) std::fprintf(stderr, "fuzz_make_seeds: %s absent: generated seeds only\n", argv[2]);
    try {
        ptmSeeds(data);
        rtiSeeds(data);
        lpSeeds();
        photoSeeds(data);
#ifdef PTMKIT_FUZZ_WITH_OIIO
        coeffSeeds(data);
#endif
    } catch (const ptm::Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
