// Reading tablet1.ptm relit through OIIO's ImageInput (the plugin, registered in-process) against
// the core's own readPtm + relight8 of the same file, in the same run. Target: ratio <= 1.1 (the
// plugin only translates). Prints raw times and the ratio; the machine may be loaded.
//   bench_oiio_read [file.ptm]     (default: $PTMKIT_TEST_DATA/ptm/tablet1.ptm)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "register.hpp"

namespace {

template <class F>
double bestOf(int runs, F&& f) {
    double best = 1e30;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

}  // namespace

int main(int argc, char** argv) {
    std::string file = argc > 1 ? argv[1] : "";
    if (file.empty()) {
        const char* env = std::getenv("PTMKIT_TEST_DATA");
        const std::string root = env && *env ? env : PTMKIT_TEST_DATA_DEFAULT;
        file = root + "/ptm/tablet1.ptm";
    }
    if (!std::filesystem::exists(file)) {
        std::printf("SKIP: %s not found (set PTMKIT_TEST_DATA or pass a .ptm)\n", file.c_str());
        return 0;
    }
    ptmkit::oiio_ptm::registerPtmFormat();
    const ptm::Vec3 light{0.5f, 0.3f, 0.8124038f};
    std::vector<std::uint8_t> core, plugin;
    auto viaCore = [&] { core = ptm::relight8(ptm::readPtm(file), light); };
    auto viaPlugin = [&] {
        OIIO::ImageSpec config;
        config.attribute("ptm:light", "0.5,0.3,0.8124038");
        auto in = OIIO::ImageInput::open(file, &config);
        if (!in) {
            std::fprintf(stderr, "%s\n", OIIO::geterror().c_str());
            std::exit(1);
        }
        plugin.resize(in->spec().image_bytes());
        in->read_image(0, 0, 0, 3, OIIO::TypeUInt8, plugin.data());
    };
    viaCore();
    viaPlugin();
    if (core != plugin) {
        std::fprintf(stderr, "the plugin's pixels differ from the core's\n");
        return 1;
    }
    const int runs = 15;
    // Interleave the two so load changes hit both alike.
    double tc = 1e30, tp = 1e30;
    for (int r = 0; r < 3; ++r) {
        tc = std::min(tc, bestOf(runs / 3, viaCore));
        tp = std::min(tp, bestOf(runs / 3, viaPlugin));
    }
    std::printf("%s: core readPtm+relight8 %.2f ms, OIIO ImageInput %.2f ms, ratio %.3f (target <= 1.1; best of %d)\n",
                file.c_str(), tc, tp, tp / tc, runs);
    return 0;
}
