// SPDX-License-Identifier: Apache-2.0
// Relights a .ptm for one light direction and writes a binary PPM, with the core API only.
//   sample_relight_ptm IN.ptm X Y Z OUT.ppm
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"

int main(int argc, char** argv) {
    if (argc != 6) {
        std::fprintf(stderr, "usage: %s IN.ptm X Y Z OUT.ppm\n", argv[0]);
        return 2;
    }
    if (!std::filesystem::exists(argv[1])) {
        std::fprintf(stderr, "%s: input not found (skipped)\n", argv[1]);
        return 77;
    }
    try {
        const ptm::Ptm p = ptm::readPtm(argv[1]);
        const ptm::Vec3 light{std::strtof(argv[2], nullptr), std::strtof(argv[3], nullptr),
                              std::strtof(argv[4], nullptr)};
        const std::vector<std::uint8_t> rgb = ptm::relight8(p, light).pixels;  // normalised by the core
        std::string ppm = "P6\n" + std::to_string(p.width()) + " " + std::to_string(p.height()) + "\n255\n";
        ppm.append(reinterpret_cast<const char*>(rgb.data()), rgb.size());
        ptm::writeFileAtomically(argv[5], std::span(reinterpret_cast<const std::uint8_t*>(ppm.data()), ppm.size()));
        std::printf("%s: %dx%d %s relit -> %s\n", argv[1], p.width(), p.height(), ptm::fileFormatName(p.file.format),
                    argv[5]);
        return 0;
    } catch (const ptm::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
