// SPDX-License-Identifier: Apache-2.0
#pragma once
// Reading options of the ptm plugin: configuration hints ("ptm:light", ...) and the query
// part of a file name ("tablet.ptm?light=0.5,0.3,0.8&mode=specular"). The table of options is
// in oiio_plugin/README.md. Everything here throws ptm::Error naming the option at fault.

#include <string>
#include <string_view>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "ptm/model.hpp"
#include "ptm/relight.hpp"

namespace ptmkit::oiio_ptm {

/// What the reader produces.
struct ReadParams {
    ptm::Vec3 light{0, 0, 1};   ///< light direction, finite and non-zero (not normalised)
    ptm::RelightParams params;  ///< mode and its parameters
    bool coefficients = false;  ///< output the coefficient planes instead of a relit image
    bool floatOutput = false;   ///< relit pixels as float instead of uint8
};

/// Applies one option; `key` without the "ptm:" prefix ("light", "mode", "gain", "kd", "ks",
/// "exponent", "output", "type"). Throws ptm::Error (field "ptm:<key>") for an unknown key or
/// a bad value.
void applyOption(ReadParams& options, std::string_view key, std::string_view value);

/// Applies every "ptm:*" attribute of an OIIO configuration spec (strings, or int/float values
/// and arrays such as float[3] for the light). Other attributes are left to OIIO.
void applyConfig(ReadParams& options, const OIIO::ImageSpec& config);

/// Applies "key=value&key=value" (keys with or without the "ptm:" prefix).
void applyQuery(ReadParams& options, std::string_view query);

/// A file name split into the file and its query: "a.ptm?light=1,0,1" -> {"a.ptm", "light=1,0,1"}.
/// A name that exists as a file, or has no '?', is all path (the query is empty).
struct SplitName {
    std::string path;
    std::string query;
};
SplitName splitQueryName(const std::string& name);

/// The names of the modes as the options spell them ("default", "diffuse-gain", ...).
const char* modeName(ptm::RelightMode mode);

}  // namespace ptmkit::oiio_ptm
