// SPDX-License-Identifier: Apache-2.0
#pragma once
// A minimal static HTTP/1.1 file server for the viewer folder, bound to 127.0.0.1 only.
// GET only, one request per connection (Connection: close), request heads capped at 8 KiB,
// 5 s read and send timeouts, at most 16 connections served at once, no path leaves the folder.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ptmkit::viewer {

/// Files answered from memory instead of the folder, by request path ("/index.html"; "/" means
/// it): `ptmkit view DIR` serves its page beside a published folder without writing into it.
using Overrides = std::map<std::string, std::vector<std::uint8_t>>;

/// The complete response (status line, headers, body) to one raw request head for the files
/// under `root` (a canonical absolute folder). A single byte range ("Range: bytes=A-B", "A-",
/// "-N") is answered 206 with only those bytes read (416 outside the file). Pure apart from
/// reading files: the socket loop and the tests share it.
std::vector<std::uint8_t> respond(const std::string& root, const std::string& requestHead,
                                  const Overrides& overrides = {});

/// The file under `root` a request target ("/a/b.js?x") names, or "" when it must not be
/// served: not starting with '/', bad %-escapes, NUL or backslash, a ".." segment, or a path
/// that (after symlinks) leaves root. "/" and "dir/" mean their index.html.
std::string resolveTarget(const std::string& root, const std::string& target);

class StaticServer {
public:
    /// Binds 127.0.0.1:port (0 = any free port). Throws ptm::Error when `folder` is not a
    /// folder or the port cannot be bound.
    StaticServer(const std::string& folder, int port, Overrides overrides = {});
    ~StaticServer();
    StaticServer(const StaticServer&) = delete;
    StaticServer& operator=(const StaticServer&) = delete;

    int port() const noexcept { return port_; }
    /// Serves until `stop` becomes true (checked at least every 100 ms); then waits for the
    /// connections in progress.
    void run(const std::atomic<bool>& stop);

private:
    std::string root_;
    Overrides overrides_;
    int fd_ = -1, port_ = 0;
};

}  // namespace ptmkit::viewer
