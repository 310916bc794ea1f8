// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file file_io.hpp
/// Whole-file reads and atomic writes: what every reader and writer of the core uses, and what
/// the tool and the glue use for files of their own.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ptm {

/// Writes `bytes` to `path` atomically (temporary file + rename). Used by every writer.
void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes);
/// Removes the temporary files of the atomic writes in progress, in any thread. Async-signal-safe
/// (only atomics and unlink): a program calls it from its SIGINT/SIGTERM handler so that an
/// interrupted write leaves nothing behind (the earlier file at the target path is untouched).
void removePendingTemporaryFiles() noexcept;
/// Reads a whole file; throws ptm::Error (naming the file) when it cannot.
std::vector<std::uint8_t> readFileBytes(const std::string& path);

}  // namespace ptm
