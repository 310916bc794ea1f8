// SPDX-License-Identifier: Apache-2.0
// ImageInput for .ptm and HSH .rti: the whole file is decoded by the core at open() and kept
// immutable, so read_native_scanlines can run from many threads at once (the ImageCache does)
// without a lock. The relit image is made once, by the first read (std::call_once).
// The bytes come from the file, or from an IOProxy the caller gives (ImageInput::open's proxy
// argument, or the "oiio:ioproxy" configuration hint), e.g. an IOMemReader over a PTM in memory.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <new>
#include <span>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/reflectance.hpp"
#include "ptm_imageio.hpp"
#include "ptm_options.hpp"

namespace ptmkit::oiio_ptm {
namespace {

/// How many leading bytes the sniffing looks at (valid_file() is called for every plugin when
/// OIIO cannot tell the format from the extension, e.g. for names with a query part).
constexpr std::size_t kSniffBytes = 4096;

ptm::ReflectanceFormat sniffFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string head(kSniffBytes, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in.gcount()));
    return ptm::sniffReflectance(head);
}

/// The proxy's first bytes, read with pread (it leaves the proxy's position alone).
ptm::ReflectanceFormat sniffProxy(OIIO::Filesystem::IOProxy& io) {
    std::string head(std::min<std::size_t>(kSniffBytes, io.size()), '\0');
    head.resize(io.pread(head.data(), head.size(), 0));
    return ptm::sniffReflectance(head);
}

/// The whole content of a proxy. A memory reader's buffer is used in place (no copy: `storage`
/// stays empty); any other proxy is read into `storage`, which then holds the bytes.
std::span<const std::uint8_t> proxyBytes(OIIO::Filesystem::IOProxy& io, std::vector<std::uint8_t>& storage,
                                         const std::string& name) {
    if (auto* mem = dynamic_cast<OIIO::Filesystem::IOMemReader*>(&io)) {
        const auto buffer = mem->buffer();
        return {buffer.data(), std::size_t(buffer.size())};
    }
    storage.resize(io.size());
    const std::size_t got = io.pread(storage.data(), storage.size(), 0);
    if (got != storage.size())
        throw ptm::Error("could read only " + std::to_string(got) + " of " + std::to_string(storage.size()) +
                             " bytes from the I/O proxy",
                         name);
    return storage;
}

int oiioThreads(int own) {
    if (own > 0) return own;
    int global = 0;
    OIIO::getattribute("threads", global);
    return global;  // 0 lets the core use every hardware thread
}

/// Attributes of a relit image: the light, the mode and its parameters.
void describeRelit(const ReadParams& o, OIIO::ImageSpec& spec) {
    spec.attribute("ptm:output", "relit");
    const ptm::Vec3 l = ptm::normalized(o.light);
    const float light[3] = {l.x, l.y, l.z};
    spec.attribute("ptm:light", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), light);
    const ptm::RelightParams& r = o.params;
    spec.attribute("ptm:mode", modeName(r.mode));
    if (r.mode == ptm::RelightMode::DiffuseGain) spec.attribute("ptm:gain", r.gain);
    if (r.mode == ptm::RelightMode::Specular) {
        spec.attribute("ptm:kd", r.kd);
        spec.attribute("ptm:ks", r.ks);
        spec.attribute("ptm:exponent", r.exponent);
    }
    // Relit colours are the file's colours, scaled; normal maps are data.
    if (r.mode != ptm::RelightMode::Normals) spec.attribute("oiio:ColorSpace", "sRGB");
}

/// A decoded file (the core's Reflectance: a PTM or an HSH RTI) and what the options make of
/// it. Immutable once built, except for the relit image made by the first read.
class Source {
public:
    Source(ptm::Reflectance r, const ReadParams& o) : texture_(std::move(r)), options_(o) {}

    OIIO::ImageSpec spec() const {
        OIIO::ImageSpec spec;
        if (options_.coefficients) {
            spec =
                OIIO::ImageSpec(texture_.width(), texture_.height(), texture_.coefficientChannels(), OIIO::TypeFloat);
            spec.channelnames = texture_.coefficientChannelNames();
            spec.attribute("ptm:output", "coefficients");
        } else {
            spec = OIIO::ImageSpec(texture_.width(), texture_.height(), 3,
                                   options_.floatOutput ? OIIO::TypeFloat : OIIO::TypeUInt8);
            describeRelit(options_, spec);
        }
        if (const ptm::Ptm* p = texture_.ptm()) {
            for (const auto& [key, value] : p->attributes) spec.attribute(key, value);
            const ptm::FileInfo& f = p->file;
            spec.attribute("ptm:format", ptm::fileFormatName(f.format));
            spec.attribute("ptm:version", f.version);
            spec.attribute("ptm:kind", p->kind() == ptm::PtmFormat::Lrgb ? "LRGB" : "RGB");
            spec.attribute("ptm:scale", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 6), f.scale.data());
            spec.attribute("ptm:bias", OIIO::TypeDesc(OIIO::TypeDesc::INT, 6), f.bias.data());
            if (f.jpegQuality > 0) spec.attribute("ptm:jpegquality", f.jpegQuality);
        } else {
            const ptm::Rti& r = *texture_.rti();
            spec.attribute("ptm:format", "RTI_HSH");
            spec.attribute("rti:bands", r.bands);
            spec.attribute("rti:terms", r.terms);
        }
        return spec;
    }

    /// Rows [y0, y1) in the spec's native layout, contiguous.
    void render(int y0, int y1, void* data, const ptm::Exec& exec) const {
        const int w = texture_.width();
        if (options_.coefficients) {
            texture_.coefficientRows(y0, y1, static_cast<float*>(data),
                                     std::ptrdiff_t(w) * texture_.coefficientChannels());
            return;
        }
        // OIIO reads in many small calls (and from many threads): relight the whole image once,
        // on the first read, with all threads; every read then copies rows.
        std::call_once(relitOnce_, [&] {
            if (options_.floatOutput)
                relitFloat_ = texture_.relightFloat(options_.light, options_.params, exec);
            else
                relit8_ = texture_.relight8(options_.light, options_.params, exec).pixels;
        });
        const std::size_t rowValues = std::size_t(w) * 3, first = std::size_t(y0) * rowValues,
                          count = std::size_t(y1 - y0) * rowValues;
        if (options_.floatOutput)
            std::memcpy(data, relitFloat_.data() + first, count * sizeof(float));
        else
            std::memcpy(data, relit8_.data() + first, count);
    }

private:
    ptm::Reflectance texture_;
    ReadParams options_;
    // Filled once by the first read (call_once makes that safe from any thread), then read-only.
    mutable std::once_flag relitOnce_;
    mutable std::vector<float> relitFloat_;
    mutable std::vector<std::uint8_t> relit8_;
};

class PtmInput final : public OIIO::ImageInput {
public:
    ~PtmInput() override { close(); }
    const char* format_name() const override { return kFormatName; }
    int supports(OIIO::string_view feature) const override { return feature == "ioproxy"; }
    bool valid_file(const std::string& filename) const override {
        return sniffFile(splitQueryName(filename).path) != ptm::ReflectanceFormat::Unknown;
    }
    /// The proxy's first bytes say whether it holds a PTM or an HSH RTI (OIIO 2.5 and later call
    /// this when a proxy is given; with 2.4 it can be called directly).
#if OIIO_VERSION >= OIIO_MAKE_VERSION(2, 5, 0)
    bool valid_file(OIIO::Filesystem::IOProxy* ioproxy) const override {
#else
    bool valid_file(OIIO::Filesystem::IOProxy* ioproxy) const {
#endif
        return isPtmOrRti(ioproxy);
    }
    bool open(const std::string& name, OIIO::ImageSpec& newspec) override {
        return open(name, newspec, OIIO::ImageSpec());
    }
    bool open(const std::string& name, OIIO::ImageSpec& newspec, const OIIO::ImageSpec& config) override;
    bool close() override {
        forgetFile();
        ioproxy_clear();  // the caller's proxy is only forgotten; a proxy OIIO made is closed
        return true;
    }
    bool read_native_scanline(int subimage, int miplevel, int y, int z, void* data) override {
        return read_native_scanlines(subimage, miplevel, y, y + 1, z, data);
    }
    bool read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) override;

    // OIIO's generic read_image/read_scanlines cost ~10 ms per 512x512 image even when no
    // conversion is needed (measured, OIIO 2.4), more than the relighting itself: a request for
    // all channels in the native type and layout goes straight to read_native_scanlines.
    using OIIO::ImageInput::read_image;
    using OIIO::ImageInput::read_scanlines;
    bool read_image(int subimage, int miplevel, int chbegin, int chend, OIIO::TypeDesc format, void* data,
                    OIIO::stride_t xstride, OIIO::stride_t ystride, OIIO::stride_t zstride,
                    OIIO::ProgressCallback progress, void* progressData) override {
        if (!progress && isNativeLayout(chbegin, chend, format, xstride, ystride))
            return read_native_scanlines(subimage, miplevel, 0, m_spec.height, 0, data);
        return OIIO::ImageInput::read_image(subimage, miplevel, chbegin, chend, format, data, xstride, ystride, zstride,
                                            progress, progressData);
    }
    bool read_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, int chbegin, int chend,
                        OIIO::TypeDesc format, void* data, OIIO::stride_t xstride, OIIO::stride_t ystride) override {
        if (isNativeLayout(chbegin, chend, format, xstride, ystride))
            return read_native_scanlines(subimage, miplevel, ybegin, yend, z, data);
        return OIIO::ImageInput::read_scanlines(subimage, miplevel, ybegin, yend, z, chbegin, chend, format, data,
                                                xstride, ystride);
    }

private:
    /// Whether a request is for whole native rows, contiguous: nothing for OIIO to convert.
    bool isNativeLayout(int chbegin, int chend, OIIO::TypeDesc format, OIIO::stride_t xstride,
                        OIIO::stride_t ystride) const {
        if (!source_ || chbegin != 0 || chend != m_spec.nchannels) return false;
        if (format != OIIO::TypeUnknown && format != m_spec.format) return false;
        const auto pixel = OIIO::stride_t(m_spec.pixel_bytes(true));
        return (xstride == OIIO::AutoStride || xstride == pixel) &&
               (ystride == OIIO::AutoStride || ystride == pixel * m_spec.width);
    }

    /// Drops the decoded file but not the I/O proxy (set_ioproxy() comes before open()).
    void forgetFile() {
        source_.reset();
        path_.clear();
        m_spec = OIIO::ImageSpec();
    }

    ptm::Exec exec() const {
        ptm::Exec e;
        e.threads = oiioThreads(threads());
        return e;
    }

    // Set by open() only: the reads share them without locking.
    std::shared_ptr<const Source> source_;
    std::string path_;  ///< the file name without its query
};

bool PtmInput::open(const std::string& name, OIIO::ImageSpec& newspec, const OIIO::ImageSpec& config) {
    forgetFile();
    ioproxy_retrieve_from_config(config);
    OIIO::Filesystem::IOProxy* const io = ioproxy();
    // With a proxy the name only labels messages (and may carry a query); the bytes are the proxy's.
    const SplitName split = splitQueryName(name);
    try {
        // Query options override configuration hints: they are the more specific request.
        ReadParams options;
        applyConfig(options, config);
        applyQuery(options, split.query);
        if (io && io->mode() != OIIO::Filesystem::IOProxy::Read)
            throw ptm::Error("the I/O proxy is not open for reading", split.path);
        // The core sniffs the bytes (and falls back on the name's extension, so its readers say
        // what is wrong with an empty or foreign file).
        if (io) {
            std::vector<std::uint8_t> storage;
            source_ = std::make_shared<const Source>(
                ptm::Reflectance::decode(proxyBytes(*io, storage, split.path), split.path, exec()), options);
        } else {
            source_ = std::make_shared<const Source>(ptm::Reflectance::read(split.path, exec()), options);
        }
        m_spec = source_->spec();
        path_ = split.path;
    } catch (const std::bad_alloc&) {
        close();
        errorfmt("{}: not enough memory to decode the file", split.path);
        return false;
    } catch (const std::exception& e) {
        close();
        errorfmt("{}", messageFor(e, split.path));
        return false;
    }
    newspec = m_spec;
    return true;
}

bool PtmInput::read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) {
    if (!source_) {
        errorfmt("ptm: no file is open");
        return false;
    }
    if (subimage != 0 || miplevel != 0 || z != 0) {
        errorfmt("{} has one subimage, one MIP level and one depth slice (asked for {}, {}, z = {})", path_, subimage,
                 miplevel, z);
        return false;
    }
    if (ybegin < 0 || yend > m_spec.height || ybegin >= yend) {
        errorfmt("{}: scanlines {}..{} are outside 0..{}", path_, ybegin, yend, m_spec.height);
        return false;
    }
    try {
        source_->render(ybegin, yend, data, exec());
    } catch (const std::exception& e) {
        errorfmt("{}", messageFor(e, path_));
        return false;
    }
    return true;
}

}  // namespace

OIIO::ImageInput* createInput() { return new PtmInput; }

bool isPtmOrRti(OIIO::Filesystem::IOProxy* ioproxy) {
    return ioproxy && ioproxy->mode() == OIIO::Filesystem::IOProxy::Read &&
           sniffProxy(*ioproxy) != ptm::ReflectanceFormat::Unknown;
}

}  // namespace ptmkit::oiio_ptm
