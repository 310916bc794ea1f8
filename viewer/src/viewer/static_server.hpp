#pragma once
// A minimal static HTTP/1.1 file server for the viewer folder, bound to 127.0.0.1 only.
// GET only, one request per connection (Connection: close), request heads capped at 8 KiB,
// 5 s read and send timeouts, at most 16 connections served at once, no path leaves the folder.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace ptmkit::viewer {

/// The complete response (status line, headers, body) to one raw request head for the files
/// under `root` (a canonical absolute folder). Pure apart from reading files: the socket loop
/// and the tests share it.
std::vector<std::uint8_t> respond(const std::string& root, const std::string& requestHead);

/// The file under `root` a request target ("/a/b.js?x") names, or "" when it must not be
/// served: not starting with '/', bad %-escapes, NUL or backslash, a ".." segment, or a path
/// that (after symlinks) leaves root. "/" and "dir/" mean their index.html.
std::string resolveTarget(const std::string& root, const std::string& target);

class StaticServer {
public:
    /// Binds 127.0.0.1:port (0 = any free port). Throws ptm::Error when `folder` is not a
    /// folder or the port cannot be bound.
    StaticServer(const std::string& folder, int port);
    ~StaticServer();
    StaticServer(const StaticServer&) = delete;
    StaticServer& operator=(const StaticServer&) = delete;

    int port() const noexcept { return port_; }
    /// Serves until `stop` becomes true (checked at least every 100 ms); then waits for the
    /// connections in progress.
    void run(const std::atomic<bool>& stop);

private:
    std::string root_;
    int fd_ = -1, port_ = 0;
};

}  // namespace ptmkit::viewer
