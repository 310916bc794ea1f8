// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: any input must parse as a .dome (and give the fit its lamps, formatted and
// parsed again to the same fields) or throw ptm::Error; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "ptm/error.hpp"
#include "ptm/lights.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const ptm::Dome d = ptm::parseDome(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.dome");
        const ptm::Dome back = ptm::parseDome(ptm::formatDome(d), "formatted.dome");
        if (back.positions3d.size() != d.positions3d.size() || back.directions.size() != d.directions.size() ||
            back.ledAdjust.size() != d.ledAdjust.size() || back.lightConfiguration != d.lightConfiguration)
            std::abort();
        (void)ptm::domeNearLights(d, d.directions.size() ? d.directions.size() : d.positions3d.size(), "fuzz.dome");
    } catch (const ptm::Error&) {
    }
    return 0;
}
