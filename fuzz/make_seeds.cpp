// Writes the fuzzer's seed corpus (one small valid file per .ptm variant) into a folder.
#include <cstdio>
#include <filesystem>

#include "fixtures.hpp"
#include "ptm/error.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
        return 2;
    }
    try {
        for (const auto& f : ptm::test::sampleFiles())
            ptm::writeFileAtomically((std::filesystem::path(argv[1]) / f.name).string(), f.bytes);
    } catch (const ptm::Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
