// SPDX-License-Identifier: Apache-2.0
// Synthesizes a larger, tileable PTM from a 256x256 crop of an example, with the core API only.
//   sample_synthesize_ptm IN.ptm WIDTH HEIGHT OUT.ptm [SEED]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/synth.hpp"

int main(int argc, char** argv) {
    if (argc != 5 && argc != 6) {
        std::fprintf(stderr, "usage: %s IN.ptm WIDTH HEIGHT OUT.ptm [SEED]\n", argv[0]);
        return 2;
    }
    if (!std::filesystem::exists(argv[1])) {
        std::fprintf(stderr, "%s: input not found (skipped)\n", argv[1]);
        return 77;
    }
    try {
        const ptm::Ptm full = ptm::readPtm(argv[1]);
        const int side = std::min({256, full.width(), full.height()});
        const ptm::Ptm example = ptm::crop(full, (full.width() - side) / 2, (full.height() - side) / 2, side, side);
        ptm::SynthesisParams params;
        params.tileable = true;
        params.seed = argc == 6 ? std::strtoull(argv[5], nullptr, 10) : 0;
        const ptm::SynthesisResult r = ptm::synthesize(example, std::atoi(argv[2]), std::atoi(argv[3]), params);
        ptm::writePtm(argv[4], r.ptm);
        std::printf("%dx%d from a %dx%d example in %.2f s (%zu blocks) -> %s\n", r.ptm.width(), r.ptm.height(), side,
                    side, r.stats.seconds, r.map.blocks.size(), argv[4]);
        return 0;
    } catch (const ptm::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
