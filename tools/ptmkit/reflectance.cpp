// SPDX-License-Identifier: Apache-2.0
#include "reflectance.hpp"

#include "inputs.hpp"

namespace ptmkit {

ptm::Reflectance loadReflectance(const std::string& path, const Args& args) {
    if (inputTypeFor(path) == InputType::Rti) return ptm::Reflectance(ptm::readRti(path), path);
    if (inputTypeFor(path) == InputType::Web) return ptm::Reflectance(ptm::readWebRti(path, makeExec(args)), path);
    return ptm::Reflectance(loadPtm(path, args), path);
}

}  // namespace ptmkit
