// SPDX-License-Identifier: Apache-2.0
#include "oiio_module.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <memory>
#include <vector>

#include "oiio_bridge/ptmkit_oiio_bridge.h"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/model.hpp"

#ifndef PTMKIT_BIN_TO_LIB
#define PTMKIT_BIN_TO_LIB "../lib"
#endif

namespace ptmkit::oiio {
namespace {

constexpr const char* kModuleName = "libptmkit_oiio_bridge.so";

struct Module {
    bool loaded = false;
    std::string error;
    decltype(&ptmkit_oiio_encode) encode = nullptr;
    decltype(&ptmkit_oiio_read) read = nullptr;
    decltype(&ptmkit_oiio_free_image) freeImage = nullptr;
    decltype(&ptmkit_oiio_free_bytes) freeBytes = nullptr;
};

std::string executableDir() {
    char buf[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    std::string path(buf, std::size_t(n));
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? "." : path.substr(0, slash);
}

template <class F>
bool bind(void* handle, const char* name, F& out) {
    out = reinterpret_cast<F>(dlsym(handle, name));
    return out != nullptr;
}

Module load() {
    Module m;
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("PTMKIT_OIIO_BRIDGE"); env && *env) candidates.emplace_back(env);
    const std::string dir = executableDir();
    candidates.push_back(dir + "/" + kModuleName);
    candidates.push_back(dir + "/" PTMKIT_BIN_TO_LIB "/ptmkit/" + kModuleName);
    std::string tried;
    for (const auto& path : candidates) {
        if (access(path.c_str(), R_OK) != 0) {
            tried += (tried.empty() ? "" : ", ") + path;
            continue;
        }
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            m.error = std::string("cannot load the OpenImageIO bridge ") + path + ": " + dlerror();
            return m;
        }
        decltype(&ptmkit_oiio_abi) abi = nullptr;
        if (!bind(handle, "ptmkit_oiio_abi", abi) || abi() != PTMKIT_OIIO_BRIDGE_ABI ||
            !bind(handle, "ptmkit_oiio_encode", m.encode) || !bind(handle, "ptmkit_oiio_read", m.read) ||
            !bind(handle, "ptmkit_oiio_free_image", m.freeImage) ||
            !bind(handle, "ptmkit_oiio_free_bytes", m.freeBytes)) {
            m.error = "the OpenImageIO bridge " + path + " does not match this ptmkit (rebuild it)";
            dlclose(handle);
            return m;
        }
        m.loaded = true;  // kept loaded for the life of the process
        return m;
    }
    m.error = std::string("EXR/TIFF need the OpenImageIO bridge module ") + kModuleName +
              " (built when OpenImageIO is found); not found at: " + tried;
    return m;
}

const Module& module() {
    static const Module m = load();
    return m;
}

const Module& require(const std::string& path) {
    const Module& m = module();
    if (!m.loaded) throw ptm::Error(m.error, path);
    return m;
}

}  // namespace

bool available(std::string* why) {
    const Module& m = module();
    if (!m.loaded && why) *why = m.error;
    return m.loaded;
}

void writeImage(const std::string& path, const FloatImage& image) {
    const Module& m = require(path);
    std::vector<char*> names;
    for (const auto& n : image.channelNames) names.push_back(const_cast<char*>(n.c_str()));
    if (!names.empty() && int(names.size()) != image.channels)
        throw ptm::Error("internal: channel names do not match the channel count", path);
    std::vector<char*> keys, values;
    for (const auto& [k, v] : image.attributes) {
        keys.push_back(const_cast<char*>(k.c_str()));
        values.push_back(const_cast<char*>(v.c_str()));
    }
    ptmkit_oiio_image img{image.width,
                          image.height,
                          image.channels,
                          const_cast<float*>(image.pixels.data()),
                          names.empty() ? nullptr : names.data(),
                          int(keys.size()),
                          keys.data(),
                          values.data()};
    unsigned char* bytes = nullptr;
    std::size_t size = 0;
    char error[512] = {0};
    if (m.encode(path.c_str(), &img, &bytes, &size, error, sizeof error) != 0) throw ptm::Error(error, path);
    std::unique_ptr<unsigned char, decltype(m.freeBytes)> owned(bytes, m.freeBytes);
    ptm::writeFileAtomically(path, {bytes, size});
}

FloatImage readImage(const std::string& path) {
    const Module& m = require(path);
    ptmkit_oiio_image img{};
    char error[512] = {0};
    // 18 coefficient planes of the largest PTM the core accepts is far beyond memory; cap at 2^31 floats.
    const std::size_t maxValues = std::size_t(1) << 31;
    if (m.read(path.c_str(), maxValues, &img, error, sizeof error) != 0) throw ptm::Error(error, path);
    std::unique_ptr<ptmkit_oiio_image, decltype(m.freeImage)> owned(&img, m.freeImage);
    FloatImage out;
    out.width = img.width;
    out.height = img.height;
    out.channels = img.channels;
    out.pixels.assign(img.pixels, img.pixels + std::size_t(img.width) * img.height * img.channels);
    for (int c = 0; c < img.channels; ++c) out.channelNames.emplace_back(img.channel_names[c]);
    for (int i = 0; i < img.attribute_count; ++i) out.attributes[img.attribute_keys[i]] = img.attribute_values[i];
    return out;
}

}  // namespace ptmkit::oiio
