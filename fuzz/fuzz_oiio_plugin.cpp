// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the OIIO plugin's reader, fed through an IOProxy as a host program (oiiotool,
// iv, OIIO's Python binding) hands it bytes: open, then the middle scanline read — relit on read
// (the default), as the raw coefficients, in specular mode and as normals. Must return false with an error message,
// never throw out of the plugin or crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "ptm_imageio.hpp"

namespace {

// `key`/`value`: one reading option ("ptm:output" = "coefficients", "ptm:mode" = "specular", ...).
void readOneRow(const std::uint8_t* data, std::size_t size, const char* key, const char* value) {
    OIIO::Filesystem::IOMemReader proxy(data, size);
    OIIO::ImageSpec config, spec;
    OIIO::Filesystem::IOProxy* p = &proxy;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &p);
    if (key) config.attribute(key, value);
    std::unique_ptr<OIIO::ImageInput> in(ptmkit::oiio_ptm::createInput());
    if (!in->open("fuzz.ptm", spec, config)) {
        if (!in->has_error()) std::abort();  // a refusal must say why
        (void)in->geterror();
        return;
    }
    std::vector<float> row(std::size_t(spec.width) * std::size_t(spec.nchannels));
    if (!in->read_scanline(spec.height / 2, 0, OIIO::TypeDesc::FLOAT, row.data())) (void)in->geterror();
    in->close();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        readOneRow(data, size, nullptr, nullptr);
        readOneRow(data, size, "ptm:output", "coefficients");
        readOneRow(data, size, "ptm:mode", "specular");
        readOneRow(data, size, "ptm:mode", "normals");
    } catch (...) {
        std::abort();  // an exception escaping the plugin into its host is a finding
    }
    return 0;
}
