// SPDX-License-Identifier: Apache-2.0
// ImageOutput for .ptm and HSH .rti: takes a coefficient image (.ptm: 9 or 18 float channels;
// .rti: 12 or 27, R.h0..B.h8; named as in ptm/coeff_image.hpp or in that order), buffers the
// scanlines as they come, and encodes the whole file in close() with the core's atomic writers
// (nothing is left behind on failure).
#include <new>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/rti.hpp"
#include "ptm_imageio.hpp"

namespace ptmkit::oiio_ptm {
namespace {

class PtmOutput final : public OIIO::ImageOutput {
public:
    ~PtmOutput() override { close(); }
    const char* format_name() const override { return kFormatName; }
    int supports(OIIO::string_view feature) const override {
        // "nchannels" and "alpha": without them oiiotool silently keeps only R,G,B of a
        // coefficient image. Scanlines are buffered, so any order is fine.
        return feature == "nchannels" || feature == "alpha" || feature == "random_access";
    }
    bool open(const std::string& name, const OIIO::ImageSpec& spec, OpenMode mode) override;
    bool write_scanline(int y, int z, OIIO::TypeDesc format, const void* data, OIIO::stride_t xstride) override;
    bool close() override;

private:
    void reset() {
        path_.clear();
        rti_ = false;
        rows_.clear();
        m_spec = OIIO::ImageSpec();
    }

    /// The buffered rows as an HSH image (planar, rtiChannels_' plane order).
    ptm::Rti bufferedRti() const;

    std::string path_;
    bool rti_ = false;  ///< writing an HSH .rti (by the name's extension), else a .ptm
    ptm::RtiChannels rtiChannels_;
    ptm::CoeffChannels channels_;
    ptm::WriteParams write_;
    std::vector<std::vector<float>> rows_;  ///< one per scanline, filled as written (memory follows the data)
    std::vector<unsigned char> scratch_;
};

/// "jpeg", "jpeg:90" -> JPEG_LRGB; anything else (absent, "none", or what another format's
/// metadata carried along, such as an EXR's "zip") -> uncompressed.
void chooseFormat(const OIIO::ImageSpec& spec, ptm::PtmFormat kind, ptm::WriteParams& w) {
    const auto [compression, quality] = spec.decode_compression_metadata("none", 95);
    if (OIIO::Strutil::iequals(compression, "jpeg")) {
        if (kind != ptm::PtmFormat::Lrgb)
            throw ptm::Error("JPEG compression is only written for LRGB PTMs (9 channels); write RGB PTMs uncompressed",
                             {}, "compression");
        w.format = ptm::FileFormat::JpegLrgb;
        w.jpegQuality = quality;
    } else {
        w.format = kind == ptm::PtmFormat::Lrgb ? ptm::FileFormat::Lrgb : ptm::FileFormat::Rgb;
    }
    const std::string version = spec.get_string_attribute("ptm:version");
    if (!version.empty()) w.version = version;
}

bool PtmOutput::open(const std::string& name, const OIIO::ImageSpec& spec, OpenMode mode) {
    reset();
    try {
        if (mode != Create) throw ptm::Error("a .ptm file holds a single image (no subimages or MIP levels)", name);
        if (spec.depth > 1) throw ptm::Error("volume images cannot be written as PTMs", name);
        if (spec.width < 1 || spec.height < 1 || spec.width > ptm::Ptm::kMaxDimension ||
            spec.height > ptm::Ptm::kMaxDimension)
            throw ptm::Error("image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                 " is outside 1.." + std::to_string(ptm::Ptm::kMaxDimension),
                             name, "size");
        rti_ = OIIO::Strutil::iequals(OIIO::Filesystem::extension(name), ".rti");
        if (rti_) {
            if (spec.nchannels != 12 && spec.nchannels != 27)
                throw ptm::Error(
                    "writing an HSH .rti needs its coefficient image (27 channels R.h0..B.h8 or 12 "
                    "R.h0..B.h3, e.g. read with --iconfig ptm:output coefficients); this image has " +
                        std::to_string(spec.nchannels) + " channels (" + OIIO::Strutil::join(spec.channelnames, ",") +
                        ")",
                    name, "channels");
            rtiChannels_ = ptm::findRtiChannels(spec.channelnames);
        } else if (spec.nchannels < ptm::planeCount(ptm::PtmFormat::Lrgb))
            throw ptm::Error(
                "writing a PTM needs a coefficient image (9 channels a0..a5,R,G,B or 18 R.a0..B.a5, "
                "e.g. read with --iconfig ptm:output coefficients); this image has " +
                    std::to_string(spec.nchannels) + " channels (" + OIIO::Strutil::join(spec.channelnames, ",") + ")",
                name, "channels");
        if (!rti_) {
            channels_ = ptm::findCoeffChannels(spec.channelnames);
            chooseFormat(spec, channels_.kind, write_);
        }
        m_spec = spec;
        m_spec.set_format(OIIO::TypeFloat);  // write_scanline converts whatever it gets to float
        m_spec.tile_width = m_spec.tile_height = m_spec.tile_depth = 0;
        rows_.assign(std::size_t(spec.height), {});
        path_ = name;
    } catch (const std::exception& e) {
        reset();
        errorfmt("{}", messageFor(e, name));
        return false;
    }
    return true;
}

bool PtmOutput::write_scanline(int y, int z, OIIO::TypeDesc format, const void* data, OIIO::stride_t xstride) {
    if (path_.empty()) {
        errorfmt("ptm: no file is open for writing");
        return false;
    }
    const int row = y - m_spec.y;
    if (row < 0 || row >= m_spec.height || z != 0) {
        errorfmt("{}: scanline {} (z = {}) is outside the image", path_, y, z);
        return false;
    }
    try {
        const auto* native = static_cast<const float*>(to_native_scanline(format, data, xstride, scratch_));
        rows_[std::size_t(row)].assign(native, native + std::size_t(m_spec.width) * std::size_t(m_spec.nchannels));
    } catch (const std::bad_alloc&) {
        errorfmt("{}: not enough memory to buffer the image", path_);
        return false;
    }
    return true;
}

bool PtmOutput::close() {
    if (path_.empty()) return true;
    bool ok = true;
    try {
        std::size_t missing = 0;
        for (const auto& r : rows_) missing += r.empty();
        if (missing)
            throw ptm::Error(std::to_string(missing) + " of " + std::to_string(rows_.size()) +
                                 " scanlines were never written; no file was written",
                             path_);
        if (rti_) {
            ptm::writeRti(path_, bufferedRti());
            reset();
            return true;
        }
        ptm::Ptm p(m_spec.width, m_spec.height, channels_.kind);
        for (int y = 0; y < m_spec.height; ++y) {
            std::vector<float>& r = rows_[std::size_t(y)];
            ptm::copyRows(ptm::CoeffView::interleaved(r.data(), m_spec.width, 1, channels_.kind, m_spec.nchannels,
                                                      std::ptrdiff_t(r.size()), channels_.order.data()),
                          p, y);
            std::vector<float>().swap(r);  // keep the peak near one copy of the image
        }
        // The grid of the file the image was read from: the writer keeps it when the values are
        // still on it (a coefficient round trip stays exact).
        const OIIO::ParamValue* scale = m_spec.find_attribute("ptm:scale", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 6));
        const OIIO::ParamValue* bias = m_spec.find_attribute("ptm:bias", OIIO::TypeDesc(OIIO::TypeDesc::INT, 6));
        if (scale && bias)
            for (int i = 0; i < 6; ++i) {
                p.file.scale[std::size_t(i)] = static_cast<const float*>(scale->data())[i];
                p.file.bias[std::size_t(i)] = static_cast<const int*>(bias->data())[i];
            }
        ptm::writePtm(path_, p, write_);
    } catch (const std::bad_alloc&) {
        errorfmt("{}: not enough memory to encode the {}", path_, rti_ ? "RTI" : "PTM");
        ok = false;
    } catch (const std::exception& e) {
        errorfmt("{}", messageFor(e, path_));
        ok = false;
    }
    reset();
    return ok;
}

ptm::Rti PtmOutput::bufferedRti() const {
    ptm::Rti r;
    r.width = m_spec.width, r.height = m_spec.height, r.bands = 3, r.terms = rtiChannels_.terms;
    const std::size_t pixels = r.pixelCount(), channels = std::size_t(m_spec.nchannels);
    r.coeffs.resize(pixels * channels);
    for (std::size_t p = 0; p < channels; ++p) {
        float* plane = r.coeffs.data() + p * pixels;
        const std::size_t source = std::size_t(rtiChannels_.order[p]);
        for (int y = 0; y < r.height; ++y) {
            const std::vector<float>& row = rows_[std::size_t(y)];
            for (int x = 0; x < r.width; ++x)
                plane[std::size_t(y) * r.width + x] = row[std::size_t(x) * channels + source];
        }
    }
    return r;
}

}  // namespace

OIIO::ImageOutput* createOutput() { return new PtmOutput; }

}  // namespace ptmkit::oiio_ptm
