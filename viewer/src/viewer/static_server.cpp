// SPDX-License-Identifier: Apache-2.0
#include "viewer/static_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <cctype>
#include <thread>

#include "ptm/error.hpp"

namespace ptmkit::viewer {
namespace {

constexpr std::size_t kMaxHead = 8192;
constexpr int kMaxConnections = 16;
constexpr int kReadTimeoutMs = 5000;

std::vector<std::uint8_t> message(int status, const char* reason, const std::string& extraHeaders = {},
                                  const std::string& contentType = "text/plain; charset=utf-8",
                                  std::vector<std::uint8_t> body = {}) {
    if (body.empty() && status != 200) {
        const std::string text = std::to_string(status) + " " + reason + "\n";
        body.assign(text.begin(), text.end());
    }
    std::string head = "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\n" + "Content-Type: " + contentType +
                       "\r\nContent-Length: " + std::to_string(body.size()) +
                       "\r\nCache-Control: no-store\r\nConnection: close\r\n" + extraHeaders + "\r\n";
    std::vector<std::uint8_t> out(head.begin(), head.end());
    out.insert(out.end(), body.begin(), body.end());
    return out;
}

const char* contentType(const std::string& path) {
    const auto dot = path.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    if (ext == "html") return "text/html; charset=utf-8";
    if (ext == "js") return "text/javascript; charset=utf-8";
    if (ext == "png") return "image/png";
    if (ext == "json") return "application/json";
    if (ext == "css") return "text/css; charset=utf-8";
    if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
    if (ext == "dzi" || ext == "xml") return "application/xml";
    if (ext == "tzi") return "application/json";
    return "application/octet-stream";
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

std::string canonical(const std::string& path) {
    char buf[PATH_MAX];
    return realpath(path.c_str(), buf) ? std::string(buf) : std::string();
}

}  // namespace

std::string resolveTarget(const std::string& root, const std::string& target) {
    if (target.empty() || target[0] != '/') return {};
    const std::string raw = target.substr(0, target.find_first_of("?#"));
    std::string path;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        if (raw[i] != '%') {
            path += raw[i];
            continue;
        }
        const int hi = i + 2 < raw.size() ? hexDigit(raw[i + 1]) : -1, lo = hi >= 0 ? hexDigit(raw[i + 2]) : -1;
        if (lo < 0) return {};
        path += char(hi * 16 + lo);
        i += 2;
    }
    if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos) return {};
    for (std::size_t start = 1; start <= path.size();) {
        const std::size_t end = std::min(path.find('/', start), path.size());
        if (path.compare(start, end - start, "..") == 0) return {};
        start = end + 1;
    }
    if (path.back() == '/') path += "index.html";
    const std::string file = canonical(root + path);
    // Symlinks may not lead out of the folder either.
    const bool inside = file.compare(0, root.size(), root) == 0 &&
                        (root.back() == '/' || file.size() == root.size() || file[root.size()] == '/');
    if (file.empty() || !inside) return {};
    return file;
}

namespace {

// The value of header `name` (case-insensitive) in a request head, or "" when absent.
std::string headerValue(const std::string& head, const std::string& name) {
    for (std::size_t at = head.find("\r\n"); at != std::string::npos && at + 2 < head.size();) {
        const std::size_t start = at + 2, end = head.find("\r\n", start);
        const std::string line = head.substr(start, end - start);
        const std::size_t colon = line.find(':');
        if (colon == name.size() && std::equal(name.begin(), name.end(), line.begin(), [](char a, char b) {
                return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
            })) {
            const std::size_t v = line.find_first_not_of(" \t", colon + 1);
            return v == std::string::npos ? std::string() : line.substr(v);
        }
        at = end;
    }
    return {};
}

// Parses a single range "bytes=A-B", "bytes=A-" or "bytes=-N" against a file of `size` bytes
// into [first, last]. false when the header is not such a range (the whole file is served);
// `satisfiable` false when it is one but lies outside the file (416).
bool parseRange(const std::string& value, std::uint64_t size, std::uint64_t& first, std::uint64_t& last,
                bool& satisfiable) {
    satisfiable = true;
    if (value.compare(0, 6, "bytes=") != 0 || value.find(',') != std::string::npos) return false;
    const std::string spec = value.substr(6);
    const std::size_t dash = spec.find('-');
    if (dash == std::string::npos) return false;
    const std::string a = spec.substr(0, dash), b = spec.substr(dash + 1);
    auto number = [](const std::string& t, std::uint64_t& out) {
        if (t.empty() || t.size() > 18 || t.find_first_not_of("0123456789") != std::string::npos) return false;
        out = std::stoull(t);
        return true;
    };
    std::uint64_t x = 0, y = 0;
    if (a.empty()) {  // the last N bytes
        if (!number(b, y)) return false;
        if (y == 0 || size == 0) return satisfiable = false, true;
        first = size - std::min(y, size), last = size - 1;
        return true;
    }
    if (!number(a, x) || (!b.empty() && !number(b, y)) || (!b.empty() && y < x)) return false;
    if (x >= size) return satisfiable = false, true;
    first = x, last = b.empty() ? size - 1 : std::min(y, size - 1);
    return true;
}

}  // namespace

std::vector<std::uint8_t> respond(const std::string& root, const std::string& head, const Overrides& overrides) {
    const std::size_t lineEnd = head.find("\r\n");
    const std::string line = head.substr(0, lineEnd);
    const std::size_t sp1 = line.find(' '), sp2 = sp1 == std::string::npos ? sp1 : line.find(' ', sp1 + 1);
    if (lineEnd == std::string::npos || sp2 == std::string::npos || line.compare(sp2 + 1, 7, "HTTP/1.") != 0)
        return message(400, "Bad Request");
    const std::string method = line.substr(0, sp1), target = line.substr(sp1 + 1, sp2 - sp1 - 1);
    if (method != "GET") return message(405, "Method Not Allowed", "Allow: GET\r\n");
    std::string bare = target.substr(0, target.find_first_of("?#"));
    if (bare == "/") bare = "/index.html";
    if (const auto it = overrides.find(bare); it != overrides.end())
        return message(200, "OK", {}, contentType(bare), it->second);
    const std::string file = resolveTarget(root, target);
    struct stat st {};
    if (file.empty() || stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return message(404, "Not Found");
    const std::uint64_t size = std::uint64_t(st.st_size);
    std::uint64_t first = 0, last = size ? size - 1 : 0;
    bool satisfiable = true;
    // Byte ranges: the tarzoom layouts fetch each tile as a range of one big file.
    const bool ranged = parseRange(headerValue(head, "Range"), size, first, last, satisfiable);
    if (ranged && !satisfiable)
        return message(416, "Range Not Satisfiable", "Content-Range: bytes */" + std::to_string(size) + "\r\n");
    std::ifstream in(file, std::ios::binary);
    std::vector<std::uint8_t> body(size ? std::size_t(last - first + 1) : 0);
    if (!body.empty()) {
        in.seekg(std::streamoff(first));
        in.read(reinterpret_cast<char*>(body.data()), std::streamsize(body.size()));
    }
    if (!in.good() && !(in.eof() && body.empty())) return message(500, "Internal Server Error");
    if (ranged)
        return message(206, "Partial Content",
                       "Content-Range: bytes " + std::to_string(first) + "-" + std::to_string(last) + "/" +
                           std::to_string(size) + "\r\nAccept-Ranges: bytes\r\n",
                       contentType(file), std::move(body));
    return message(200, "OK", "Accept-Ranges: bytes\r\n", contentType(file), std::move(body));
}

StaticServer::StaticServer(const std::string& folder, int port, Overrides overrides)
    : root_(canonical(folder)), overrides_(std::move(overrides)) {
    struct stat st {};
    if (root_.empty() || stat(root_.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw ptm::Error("not a folder", folder, "serve");
    if (port < 0 || port > 65535) throw ptm::Error("port " + std::to_string(port) + " is outside 0..65535", {}, "port");
    fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw ptm::Error(std::string("cannot create a socket: ") + std::strerror(errno), {}, "serve");
    const int yes = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(std::uint16_t(port));
    socklen_t len = sizeof addr;
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || listen(fd_, 64) != 0 ||
        getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
        const std::string why = std::strerror(errno);
        close(fd_);
        throw ptm::Error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why, {}, "port");
    }
    port_ = ntohs(addr.sin_port);
}

StaticServer::~StaticServer() {
    if (fd_ >= 0) close(fd_);
}

namespace {

void serveConnection(const std::string& root, const Overrides& overrides, int fd) {
    std::string head;
    char buf[2048];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kReadTimeoutMs);
    while (head.find("\r\n\r\n") == std::string::npos && head.size() <= kMaxHead) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        pollfd p{fd, POLLIN, 0};
        if (left.count() <= 0 || poll(&p, 1, int(left.count())) <= 0) return;  // silent or slow client: drop
        const ssize_t got = recv(fd, buf, sizeof buf, 0);
        if (got <= 0) return;
        head.append(buf, std::size_t(got));
    }
    const bool tooLarge = head.size() > kMaxHead;
    const std::vector<std::uint8_t> out =
        tooLarge ? message(431, "Request Header Fields Too Large") : respond(root, head, overrides);
    for (std::size_t sent = 0; sent < out.size();) {
        const ssize_t n = send(fd, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) {
            if (n < 0 && errno == EINTR) continue;
            return;  // the browser went away
        }
        sent += std::size_t(n);
    }
    if (tooLarge) {
        // Closing with unread request bytes would reset the connection and lose the answer:
        // signal the end, then discard what the client still sends (bounded in time and size).
        shutdown(fd, SHUT_WR);
        pollfd p{fd, POLLIN, 0};
        for (int i = 0; i < 64 && poll(&p, 1, 200) > 0 && recv(fd, buf, sizeof buf, 0) > 0; ++i) {
        }
    }
}

}  // namespace

void StaticServer::run(const std::atomic<bool>& stop) {
    std::atomic<int> active{0};
    while (!stop.load()) {
        if (active.load() >= kMaxConnections) {  // bounded: further clients wait in the backlog
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            continue;
        }
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, 100) <= 0) continue;  // timeout or EINTR (Ctrl-C): re-check stop
        const int client = accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (client < 0) continue;
        // A client that stops reading must not hold a connection (and the shutdown) forever.
        timeval sendTimeout{kReadTimeoutMs / 1000, 0};
        setsockopt(client, SOL_SOCKET, SO_SNDTIMEO, &sendTimeout, sizeof sendTimeout);
        ++active;
        std::thread([this, client, &active] {
            serveConnection(root_, overrides_, client);
            close(client);
            --active;
        }).detach();
    }
    while (active.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

}  // namespace ptmkit::viewer
