// libFuzzer target: any input must decode or throw ptm::Error (anything else is a finding;
// ASan/UBSan report memory and undefined-behaviour errors).
#include <cstddef>
#include <cstdint>

#include "ptm/error.hpp"
#include "ptm/format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ptm::Exec exec;
    exec.threads = 1;  // no thread start-up per input
    try {
        ptm::decodePtm({data, size}, "fuzz.ptm", exec);
    } catch (const ptm::Error&) {
    }
    return 0;
}
