// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file error.hpp
/// The exception types thrown by the ptmkit core: Error, and Cancelled (a kind of Error).

#include <stdexcept>
#include <string>

namespace ptm {

/// Every failure in the core is reported as a ptm::Error. The message is complete and
/// human readable ("tablet.ptm: scale line: expected 6 numbers, found 5"); the
/// structured parts are kept so glue layers can translate them to their own idiom.
class Error : public std::runtime_error {
public:
    /// @param message  what is wrong (without the file name)
    /// @param file     the file concerned, or empty
    /// @param field    the header field / parameter concerned, or empty
    explicit Error(const std::string& message, std::string file = {}, std::string field = {});

    const std::string& file() const noexcept { return file_; }
    const std::string& field() const noexcept { return field_; }
    /// The message without the "file: field: " prefix.
    const std::string& reason() const noexcept { return reason_; }

private:
    std::string file_, field_, reason_;
};

/// Thrown when a progress callback (Exec::progress) asked to stop a long operation.
///
/// Cancelled derives from Error on purpose: a caller that only reports failures
/// (`catch (const ptm::Error&)`, as the OpenCV module and the OIIO plugin do) also stops cleanly on a
/// cancel, with the message "operation cancelled". A caller that must tell a cancel from a failure
/// catches Cancelled *before* Error, as tools/ptmkit/main.cpp does. Code that catches an Error to add
/// context and rethrow a new Error must let Cancelled through unchanged (`catch (const Cancelled&)
/// { throw; }` first), or the cancel turns into an ordinary failure.
class Cancelled : public Error {
public:
    Cancelled() : Error("operation cancelled") {}
};

}  // namespace ptm
