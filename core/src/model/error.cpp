// SPDX-License-Identifier: Apache-2.0
#include "ptm/error.hpp"

namespace ptm {
namespace {
std::string compose(const std::string& message, const std::string& file, const std::string& field) {
    std::string s;
    if (!file.empty()) s += file + ": ";
    if (!field.empty()) s += field + ": ";
    return s + message;
}
}  // namespace

Error::Error(const std::string& message, std::string file, std::string field)
    : std::runtime_error(compose(message, file, field)),
      file_(std::move(file)),
      field_(std::move(field)),
      reason_(message) {}

}  // namespace ptm
