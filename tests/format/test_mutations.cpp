// SPDX-License-Identifier: Apache-2.0
// Regression companion of the fuzzer: a few hundred mutated / truncated valid files (fixed
// seed) must each decode or throw ptm::Error -- never crash, hang or throw anything else.
#include <gtest/gtest.h>

#include <random>

#include "fixtures.hpp"
#include "ptm/error.hpp"
#include "ptm/rti.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

Bytes mutate(Bytes b, std::mt19937& rng) {
    auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
    // Header bytes are the interesting ones: aim half of the edits at the first 300 bytes.
    auto position = [&]() { return pick(2) ? pick(std::min<std::size_t>(b.size(), 300)) : pick(b.size()); };
    static const std::uint8_t interesting[] = {0, 0xFF, '\n', '\r', ' ', '-', '+', '0', '9', '.', 0xD8, 0xD9};
    const int edits = 1 + int(pick(4));
    for (int e = 0; e < edits && !b.empty(); ++e) {
        switch (pick(6)) {
            case 0:
                b[position()] ^= std::uint8_t(1u << pick(8));
                break;
            case 1:
                b[position()] = interesting[pick(sizeof interesting)];
                break;
            case 2:
                b.resize(pick(b.size()));
                break;  // truncate
            case 3:
                b.erase(b.begin() + std::ptrdiff_t(position()));
                break;
            case 4:
                b.insert(b.begin() + std::ptrdiff_t(position()), interesting[pick(sizeof interesting)]);
                break;
            default:
                b[position()] = std::uint8_t(pick(256));
                break;
        }
    }
    return b;
}

// Decodes `trials` mutants of the seeds; every outcome must be a result or a ptm::Error.
template <class Decode>
void fuzzDecoder(const std::vector<Bytes>& seeds, int trials, Decode decode) {
    std::mt19937 rng(20261214);
    int accepted = 0, rejected = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const Bytes file = mutate(seeds[std::size_t(trial) % seeds.size()], rng);
        try {
            decode(file);
            ++accepted;
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), "mutant");
            ++rejected;
        } catch (const std::exception& e) {
            ADD_FAILURE() << "trial " << trial << ": unexpected exception " << e.what();
        }
    }
    // Both outcomes must occur, or the mutations were not exercising the reader.
    EXPECT_GT(accepted, trials / 20);
    EXPECT_GT(rejected, trials / 20);
}

}  // namespace

TEST(Mutations, MutatedPtmFilesDecodeOrThrowPtmError) {
    std::vector<Bytes> seeds;
    for (const NamedFile& f : sampleFiles()) {
        ASSERT_NO_THROW(decodePtm(f.bytes)) << f.name;
        seeds.push_back(f.bytes);
    }
    fuzzDecoder(seeds, 400, [](const Bytes& b) {
        const Ptm p = decodePtm(b, "mutant");
        EXPECT_EQ(p.data().size(), p.pixelCount() * std::size_t(p.planes()));
    });
}

TEST(Mutations, MutatedRtiFilesDecodeOrThrowPtmError) {
    const std::vector<Bytes> seeds = {rtiFile(5, 4, 9), rtiFile(3, 3, 4, "3\n3 3 3\n4 2 1\n")};
    fuzzDecoder(seeds, 200, [](const Bytes& b) {
        const Rti r = decodeRti(b, "mutant");
        EXPECT_EQ(r.coeffs.size(), r.pixelCount() * std::size_t(r.bands * r.terms));
    });
}
