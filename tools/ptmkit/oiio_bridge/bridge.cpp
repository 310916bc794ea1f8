// SPDX-License-Identifier: Apache-2.0
// The OpenImageIO bridge module of the ptmkit tool (see ptmkit_oiio_bridge.h).
#include "ptmkit_oiio_bridge.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

int fail(char* error, std::size_t size, const std::string& message) {
    if (error && size) std::snprintf(error, size, "%s", message.c_str());
    return 1;
}

char* duplicate(const std::string& s) {
    char* p = static_cast<char*>(std::malloc(s.size() + 1));
    if (p) std::memcpy(p, s.c_str(), s.size() + 1);
    return p;
}

std::string lastError(const OIIO::ImageInput* in) {
    std::string e = in ? in->geterror() : OIIO::geterror();
    return e.empty() ? "unknown OpenImageIO error" : e;
}

}  // namespace

extern "C" int ptmkit_oiio_abi(void) { return PTMKIT_OIIO_BRIDGE_ABI; }

extern "C" int ptmkit_oiio_encode(const char* path, const ptmkit_oiio_image* image, unsigned char** bytes,
                                  std::size_t* size, char* error, std::size_t error_size) {
    try {
        std::vector<unsigned char> buffer;
        OIIO::Filesystem::IOVecOutput proxy(buffer);
        auto out = OIIO::ImageOutput::create(path, &proxy);
        if (!out) return fail(error, error_size, "no OpenImageIO writer for this file type: " + OIIO::geterror());
        if (!out->supports("ioproxy"))
            return fail(error, error_size,
                        std::string("the OpenImageIO ") + out->format_name() + " writer cannot encode to memory");
        OIIO::ImageSpec spec(image->width, image->height, image->channels, OIIO::TypeDesc::FLOAT);
        if (image->channel_names) {
            spec.channelnames.clear();
            for (int c = 0; c < image->channels; ++c) spec.channelnames.emplace_back(image->channel_names[c]);
            spec.alpha_channel = -1;  // coefficient channels named "A..." are not alpha
        }
        for (int i = 0; i < image->attribute_count; ++i)
            spec.attribute(image->attribute_keys[i], image->attribute_values[i]);
        if (std::strcmp(out->format_name(), "openexr") == 0) spec.attribute("compression", "zip");
        if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image->pixels) || !out->close()) {
            std::string e = out->geterror();
            return fail(error, error_size, e.empty() ? "OpenImageIO could not encode the image" : e);
        }
        out.reset();
        *bytes = static_cast<unsigned char*>(std::malloc(buffer.size() ? buffer.size() : 1));
        if (!*bytes) return fail(error, error_size, "out of memory");
        std::memcpy(*bytes, buffer.data(), buffer.size());
        *size = buffer.size();
        return 0;
    } catch (const std::exception& e) {
        return fail(error, error_size, e.what());
    }
}

extern "C" int ptmkit_oiio_read(const char* path, std::size_t max_values, ptmkit_oiio_image* image, char* error,
                                std::size_t error_size) {
    std::memset(image, 0, sizeof *image);
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) return fail(error, error_size, lastError(nullptr));
        const OIIO::ImageSpec& spec = in->spec();
        if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.depth != 1)
            return fail(error, error_size, "not a 2D image with at least one channel");
        const std::size_t values = std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels);
        if (values > max_values)
            return fail(error, error_size,
                        "image too large (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                            std::to_string(spec.nchannels) + ")");
        std::vector<float> pixels(values);
        if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
            return fail(error, error_size, lastError(in.get()));
        image->width = spec.width;
        image->height = spec.height;
        image->channels = spec.nchannels;
        image->pixels = static_cast<float*>(std::malloc(values * sizeof(float)));
        image->channel_names = static_cast<char**>(std::calloc(std::size_t(spec.nchannels), sizeof(char*)));
        std::vector<std::pair<std::string, std::string>> attributes;
        for (const auto& p : spec.extra_attribs)
            if (p.type() == OIIO::TypeDesc::STRING) attributes.emplace_back(p.name().string(), p.get_string());
        image->attribute_keys = static_cast<char**>(std::calloc(attributes.size() + 1, sizeof(char*)));
        image->attribute_values = static_cast<char**>(std::calloc(attributes.size() + 1, sizeof(char*)));
        if (!image->pixels || !image->channel_names || !image->attribute_keys || !image->attribute_values) {
            ptmkit_oiio_free_image(image);
            return fail(error, error_size, "out of memory");
        }
        std::memcpy(image->pixels, pixels.data(), values * sizeof(float));
        for (int c = 0; c < spec.nchannels; ++c) image->channel_names[c] = duplicate(spec.channel_name(c));
        image->attribute_count = int(attributes.size());
        for (std::size_t i = 0; i < attributes.size(); ++i) {
            image->attribute_keys[i] = duplicate(attributes[i].first);
            image->attribute_values[i] = duplicate(attributes[i].second);
        }
        return 0;
    } catch (const std::exception& e) {
        ptmkit_oiio_free_image(image);
        return fail(error, error_size, e.what());
    }
}

extern "C" void ptmkit_oiio_free_image(ptmkit_oiio_image* image) {
    if (!image) return;
    if (image->channel_names)
        for (int c = 0; c < image->channels; ++c) std::free(image->channel_names[c]);
    for (int i = 0; i < image->attribute_count; ++i) {
        std::free(image->attribute_keys[i]);
        std::free(image->attribute_values[i]);
    }
    std::free(image->channel_names);
    std::free(image->attribute_keys);
    std::free(image->attribute_values);
    std::free(image->pixels);
    std::memset(image, 0, sizeof *image);
}

extern "C" void ptmkit_oiio_free_bytes(unsigned char* bytes) { std::free(bytes); }
