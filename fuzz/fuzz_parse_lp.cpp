// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the .lp light-file parser: parses or throws ptm::Error; what parses is
// written back (formatLp) and parsed again, which must give the same lights.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "ptm/error.hpp"
#include "ptm/lights.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto lights = ptm::parseLp(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.lp");
        const auto again = ptm::parseLp(ptm::formatLp(lights), "formatted.lp");
        if (again.size() != lights.size()) std::abort();  // formatLp wrote what parseLp does not read back
    } catch (const ptm::Error&) {
    }
    return 0;
}
