// SPDX-License-Identifier: Apache-2.0
// Unit tests of the viewer's C++ side: texture packing, metadata, embedded assets, HTTP server.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/material.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"
#include "viewer/static_server.hpp"
#include "viewer/textures.hpp"
#include "viewer/web_page.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace ptmkit::viewer;

namespace {

ptm::Ptm randomPtm(int w, int h, ptm::PtmFormat kind, unsigned seed) {
    ptm::Ptm p(w, h, kind);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> coeff(-0.8f, 1.2f), colour(0.0f, 1.0f);
    for (int q = 0; q < p.planes(); ++q)
        for (std::size_t k = 0; k < p.pixelCount(); ++k)
            p.plane(q)[k] = (kind == ptm::PtmFormat::Lrgb && q >= 6) ? colour(rng) : coeff(rng);
    return p;
}

float decoded(const ViewerTextures& t, int plane, std::size_t pixel) {
    const TextureLayer& l = t.layers[std::size_t(plane / 3)];
    const int k = plane % 3;
    return float(l.rgb[pixel * 3 + std::size_t(k)]) / 255.0f * l.mul[std::size_t(k)] + l.add[std::size_t(k)];
}

// The largest |decoded - original| over all planes and pixels.
float worstDecodeError(const ptm::Ptm& p, const ViewerTextures& t) {
    float worst = 0;
    for (int q = 0; q < p.planes(); ++q)
        for (std::size_t k = 0; k < p.pixelCount(); ++k)
            worst = std::max(worst, std::abs(decoded(t, q, k) - p.plane(q)[k]));
    return worst;
}

}  // namespace

TEST(ViewerTextures, FilePtmsRoundTripExactly) {
    for (ptm::PtmFormat kind : {ptm::PtmFormat::Lrgb, ptm::PtmFormat::Rgb}) {
        // Through the file format: every plane then lies on the file's 8-bit lattice.
        const ptm::Ptm p = ptm::decodePtm(ptm::encodePtm(randomPtm(19, 7, kind, 1)));
        const ViewerTextures t = packTextures(p);
        EXPECT_EQ(t.layers.size(), std::size_t(p.planes() / 3));
        EXPECT_EQ(t.maxError, 0.0f);
        // Only float rounding of (b/255)*mul + add versus (b - bias)*scale/255 remains.
        EXPECT_LT(worstDecodeError(p, t), 2e-6f);
    }
}

TEST(ViewerTextures, ComputedPtmsAreQuantisedWithinHalfAStep) {
    const ptm::Ptm p = randomPtm(16, 16, ptm::PtmFormat::Lrgb, 2);
    const ViewerTextures t = packTextures(p);
    EXPECT_GT(t.maxError, 0.0f);
    EXPECT_LE(t.maxError, 2.0f / 510.0f + 1e-6f);  // plane ranges are at most 2 wide
    EXPECT_LE(worstDecodeError(p, t), t.maxError + 1e-6f);
}

TEST(ViewerTextures, NormalsAreTheCpuNormalsIn16Bits) {
    const ptm::Ptm p = ptm::decodePtm(ptm::encodePtm(randomPtm(9, 5, ptm::PtmFormat::Lrgb, 3)));
    const ViewerTextures t = packTextures(p);
    const std::vector<float> n = ptm::computeNormals(p);
    ASSERT_EQ(t.normals.size(), n.size());
    for (std::size_t k = 0; k < n.size(); ++k)
        EXPECT_NEAR(t.normals[k] / 65535.0 * 2 - 1, n[k], 1.01 / 65535);  // half a step + float rounding
}

TEST(ViewerTextures, MaterialIsTheCoresSurfaceMapsIn8Bits) {
    // material.png: base colour RGB and roughness A of ptm::computeSurfaceMaps; an HSH image has none,
    // nor does a PTM that reflects no light; the metadata names it only when there is one.
    const ptm::Ptm p = ptm::decodePtm(ptm::encodePtm(randomPtm(9, 5, ptm::PtmFormat::Lrgb, 3)));
    const ViewerTextures t = packTextures(p);
    const ptm::MaterialMaps m = ptm::computeSurfaceMaps(p);
    ASSERT_EQ(t.material.size(), 4u * 9 * 5);
    for (std::size_t i = 0; i < 9 * 5; ++i) {
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(t.material[4 * i + k] / 255.0, m.baseColour[3 * i + k], 0.5 / 255 + 1e-6);
        EXPECT_NEAR(t.material[4 * i + 3] / 255.0, m.roughness[i], 0.5 / 255 + 1e-6);
    }
    EXPECT_NE(metadataScript(t, "x.ptm", {"a", "b", "c"}, "n.png", "material.png")
                  .find("\"material\": {\"url\": \"material.png\"}"),
              std::string::npos);
    EXPECT_EQ(metadataScript(t, "x.ptm", {"a", "b", "c"}, "n.png").find("material"), std::string::npos);
    EXPECT_TRUE(packTextures(ptm::Ptm(4, 4, ptm::PtmFormat::Lrgb)).material.empty());
}

TEST(ViewerTextures, RejectsNonFiniteAndEmpty) {
    ptm::Ptm p = randomPtm(4, 4, ptm::PtmFormat::Lrgb, 4);
    p.plane(2)[5] = std::nanf("");
    EXPECT_THROW(packTextures(p), ptm::Error);
    EXPECT_THROW(packTextures(ptm::Ptm{}), ptm::Error);
}

namespace {

// An HSH image with random coefficients, read back from its file (so on the file's byte grid).
ptm::Rti randomRti(int w, int h, int bands, int terms, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> coeff(-1.5f, 1.5f);
    ptm::Rti r;
    r.width = w, r.height = h, r.bands = bands, r.terms = terms;
    r.coeffs.resize(r.pixelCount() * std::size_t(bands * terms));
    for (float& c : r.coeffs) c = coeff(rng);
    return ptm::decodeRti(ptm::encodeRti(r));
}

// Largest |texel/255 * mul + add - coefficient| over an HSH image's planes, as the shader decodes.
float worstHshDecodeError(const ptm::Rti& r, const ViewerTextures& t) {
    float worst = 0;
    for (int q = 0; q < r.bands * r.terms; ++q) {
        const TextureLayer& layer = t.layers[std::size_t(q / 3)];
        const int k = q % 3;
        for (std::size_t i = 0; i < r.pixelCount(); ++i) {
            const float decoded = float(layer.rgb[i * 3 + std::size_t(k)]) / 255.0f * layer.mul[std::size_t(k)] +
                                  layer.add[std::size_t(k)];
            worst = std::max(worst, std::abs(decoded - r.plane(q / r.terms, q % r.terms)[i]));
        }
    }
    return worst;
}

}  // namespace

TEST(ViewerTextures, HshFilesRoundTripOnTheirPerTermScaleAndBias) {
    for (const auto& [bands, terms] :
         {std::pair{3, 9}, std::pair{3, 4}, std::pair{1, 9}, std::pair{1, 4}, std::pair{1, 1}}) {
        const ptm::Rti r = randomRti(11, 6, bands, terms, unsigned(bands * 10 + terms));
        const ViewerTextures t = packTextures(r);
        EXPECT_EQ(t.hshBands, bands);
        EXPECT_EQ(t.hshTerms, terms);
        EXPECT_EQ(t.kindName(), "hsh");
        ASSERT_EQ(t.layers.size(), std::size_t((bands * terms + 2) / 3)) << bands << "x" << terms;
        EXPECT_EQ(t.maxError, 0.0f) << bands << "x" << terms;
        EXPECT_LT(worstHshDecodeError(r, t), 4e-7f) << bands << "x" << terms;  // one float rounding
        // Each plane's layer channel carries its term's scale and bias; padding channels are zero.
        for (int q = 0; q < 3 * int(t.layers.size()); ++q) {
            const TextureLayer& layer = t.layers[std::size_t(q / 3)];
            if (q < bands * terms) {
                EXPECT_EQ(layer.mul[std::size_t(q % 3)], r.scale[std::size_t(q % terms)]);
                EXPECT_EQ(layer.add[std::size_t(q % 3)], r.bias[std::size_t(q % terms)]);
            } else {
                EXPECT_EQ(layer.mul[std::size_t(q % 3)], 0.0f);
                for (std::size_t i = 0; i < r.pixelCount(); ++i) ASSERT_EQ(layer.rgb[i * 3 + std::size_t(q % 3)], 0);
            }
        }
        // The normals are the core's (computeNormals, what the enhancement modes use).
        const std::vector<float> n = ptm::computeNormals(r);
        ASSERT_EQ(t.normals.size(), n.size());
        for (std::size_t k = 0; k < n.size(); ++k) ASSERT_NEAR(t.normals[k] / 65535.0 * 2 - 1, n[k], 1.01 / 65535);
    }
}

TEST(ViewerTextures, ComputedHshIsQuantisedWithinHalfAStepAndBadImagesAreRefused) {
    ptm::Rti r = randomRti(8, 5, 3, 9, 7);
    r.scale.clear(), r.bias.clear();  // no byte grid: each plane over its own range
    r.coeffs[3] += 1e-3f;
    const ViewerTextures t = packTextures(r);
    EXPECT_GT(t.maxError, 0.0f);
    EXPECT_LE(t.maxError, 3.0f / 510.0f + 1e-6f);  // ranges at most 3 wide
    EXPECT_LE(worstHshDecodeError(r, t), t.maxError + 1e-6f);
    ptm::Rti bad = r;
    bad.coeffs[5] = INFINITY;
    EXPECT_THROW(packTextures(bad), ptm::Error);
    bad = r;
    bad.bands = 2;
    EXPECT_THROW(packTextures(bad), ptm::Error);
    bad = r;
    bad.coeffs.pop_back();
    EXPECT_THROW(packTextures(bad), ptm::Error);
}

TEST(ViewerMetadata, DescribesHshBandsAndTerms) {
    const ViewerTextures t = packTextures(randomRti(4, 3, 1, 4, 9));
    const std::string s = metadataScript(t, "gray.rti", {"l0.png", "l1.png"}, "n.png");
    EXPECT_NE(s.find("\"kind\": \"hsh\""), std::string::npos) << s;
    EXPECT_NE(s.find("\"bands\": 1, \"terms\": 4"), std::string::npos) << s;
    EXPECT_NE(s.find("\"url\": \"l1.png\""), std::string::npos) << s;
}

TEST(ViewerMetadata, DescribesLayersAndEscapesNames) {
    const ViewerTextures t = packTextures(ptm::decodePtm(ptm::encodePtm(randomPtm(5, 3, ptm::PtmFormat::Lrgb, 5))));
    const std::string s = metadataScript(t, "a \"b\"\\c</script>.ptm", {"l0.png", "l1.png", "l2.png"}, "n.png");
    EXPECT_NE(s.find("window.PTM_VIEWER_DATA = {"), std::string::npos);
    EXPECT_NE(s.find("\"width\": 5, \"height\": 3"), std::string::npos);
    EXPECT_NE(s.find("\"kind\": \"lrgb\""), std::string::npos);
    EXPECT_NE(s.find("\"url\": \"l2.png\""), std::string::npos);
    EXPECT_NE(s.find("\"a \\\"b\\\"\\\\c\\u003c/script>.ptm\""), std::string::npos);
    EXPECT_THROW(metadataScript(t, "x", {"only-one.png"}, "n.png"), ptm::Error);
}

TEST(ViewerMetadata, DataUrlsAreBase64) {
    EXPECT_EQ(pngDataUrl({'M', 'a', 'n'}), "data:image/png;base64,TWFu");
    EXPECT_EQ(pngDataUrl({'M', 'a'}), "data:image/png;base64,TWE=");
    EXPECT_EQ(pngDataUrl({'M'}), "data:image/png;base64,TQ==");
    EXPECT_EQ(pngDataUrl({}), "data:image/png;base64,");
}

TEST(ViewerAssets, PageAndEveryScriptItLoadsAreEmbedded) {
    std::map<std::string, std::string> files;
    for (const Asset& a : webAssets()) files[a.name] = std::string(reinterpret_cast<const char*>(a.data), a.size);
    ASSERT_TRUE(files.count("index.html"));
    for (const char* script : {"png.js", "meshes.js", "shaders.js", "viewer.js"}) {
        ASSERT_TRUE(files.count(script)) << script;
        EXPECT_GT(files[script].size(), 500u) << script;
        EXPECT_NE(files["index.html"].find(std::string("src=\"") + script + "\""), std::string::npos) << script;
    }
    EXPECT_NE(files["index.html"].find("src=\"ptm.js\""), std::string::npos);
}

TEST(ViewerServer, ResolvesOnlyPathsInsideTheFolder) {
    const ptm::test::TempDir dir("viewer");
    dir.write("index.html", "<html>");
    dir.write("a b.js", "x");
    fs::create_directories(dir.path / "sub");
    dir.write("sub/index.html", "sub");
    const fs::path outside = dir.path.string() + "_outside.txt";  // a sibling of the served folder
    std::ofstream(outside) << "secret";
    fs::create_symlink(outside, dir.path / "link.txt");
    const std::string root = dir.path.string();

    EXPECT_EQ(resolveTarget(root, "/"), root + "/index.html");
    EXPECT_EQ(resolveTarget(root, "/index.html?light=0,0,1#x"), root + "/index.html");
    EXPECT_EQ(resolveTarget(root, "/a%20b.js"), root + "/a b.js");
    EXPECT_EQ(resolveTarget(root, "/sub/"), root + "/sub/index.html");
    for (const char* bad : {"index.html", "", "/../x", "/sub/../../x", "/%2e%2e/x", "/%2E%2E", "/a\\b", "/x%00y",
                            "/%G0", "/%4", "/missing.js", "/link.txt"})
        EXPECT_EQ(resolveTarget(root, bad), "") << bad;
    fs::remove(outside);
}

TEST(ViewerServer, AnswersGetOnlyWithTheFile) {
    const ptm::test::TempDir dir("viewer");
    dir.write("index.html", "<html>hello</html>");
    fs::create_directories(dir.path / "sub");
    const std::string root = dir.path.string();
    auto text = [&](const std::string& head) {
        const auto r = respond(root, head);
        return std::string(r.begin(), r.end());
    };
    const std::string ok = text("GET /index.html HTTP/1.1\r\nHost: x\r\n\r\n");
    EXPECT_EQ(ok.rfind("HTTP/1.1 200 OK\r\n", 0), 0u);
    EXPECT_NE(ok.find("Content-Type: text/html"), std::string::npos);
    EXPECT_NE(ok.find("Content-Length: 18\r\n"), std::string::npos);
    EXPECT_EQ(ok.substr(ok.size() - 18), "<html>hello</html>");
    EXPECT_EQ(text("POST /index.html HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 405", 0), 0u);
    EXPECT_EQ(text("HEAD / HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 405", 0), 0u);
    EXPECT_EQ(text("GET /sub HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0), 0u);
    EXPECT_EQ(text("GET /../../etc/passwd HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0), 0u);
    EXPECT_EQ(text("nonsense\r\n\r\n").rfind("HTTP/1.1 400", 0), 0u);
    EXPECT_EQ(text("GET / SPDY/3\r\n\r\n").rfind("HTTP/1.1 400", 0), 0u);
}

TEST(ViewerServer, AnswersByteRanges) {
    const ptm::test::TempDir dir("viewer");
    dir.write("tiles.tzb", "0123456789");
    const std::string root = dir.path.string();
    auto get = [&](const std::string& range) {
        const auto r = respond(root, "GET /tiles.tzb HTTP/1.1\r\nHost: x\r\nrange:  " + range + "\r\n\r\n");
        return std::string(r.begin(), r.end());
    };
    const std::string mid = get("bytes=2-5");
    EXPECT_EQ(mid.rfind("HTTP/1.1 206 Partial Content\r\n", 0), 0u) << mid;
    EXPECT_NE(mid.find("Content-Range: bytes 2-5/10\r\n"), std::string::npos);
    EXPECT_NE(mid.find("Content-Length: 4\r\n"), std::string::npos);
    EXPECT_EQ(mid.substr(mid.size() - 4), "2345");
    EXPECT_EQ(get("bytes=7-").substr(get("bytes=7-").size() - 3), "789");
    EXPECT_EQ(get("bytes=-2").substr(get("bytes=-2").size() - 2), "89");
    EXPECT_NE(get("bytes=8-100").find("Content-Range: bytes 8-9/10"), std::string::npos);  // clipped to the file
    EXPECT_EQ(get("bytes=10-12").rfind("HTTP/1.1 416", 0), 0u);                            // beyond it
    EXPECT_NE(get("bytes=10-12").find("Content-Range: bytes */10"), std::string::npos);
    // Not a single well-formed range: the whole file.
    for (const char* odd :
         {"bytes=5-2", "bytes=1-2,4-5", "items=0-1", "bytes=x-1", "bytes=-", "bytes=99999999999999999999-"}) {
        const std::string r = get(odd);
        EXPECT_EQ(r.rfind("HTTP/1.1 200 OK", 0), 0u) << odd;
        EXPECT_EQ(r.substr(r.size() - 10), "0123456789") << odd;
    }
}

TEST(ViewerServer, AnswersOverridesFromMemory) {
    const ptm::test::TempDir dir("viewer");
    dir.write("index.html", "on disk");
    dir.write("a.jpg", "jpeg");
    const std::string root = dir.path.string();
    const Overrides page{{"/index.html", {'m', 'e', 'm'}}};
    for (const char* target : {"/", "/index.html", "/?zoom=1", "/index.html#x"}) {
        const auto r = respond(root, std::string("GET ") + target + " HTTP/1.1\r\n\r\n", page);
        const std::string text(r.begin(), r.end());
        EXPECT_EQ(text.substr(text.size() - 3), "mem") << target;
        EXPECT_NE(text.find("text/html"), std::string::npos);
    }
    const auto r = respond(root, "GET /a.jpg HTTP/1.1\r\n\r\n", page);
    EXPECT_NE(std::string(r.begin(), r.end()).find("Content-Type: image/jpeg"), std::string::npos);
}

TEST(WebPage, InlinesItsScriptsAndNamesTheLayout) {
    for (const char* layout : {"image", "deepzoom", "tarzoom", "itarzoom"}) {
        const std::string html = webViewerPage(layout);
        EXPECT_EQ(html.find("<script src="), std::string::npos) << "self-contained";
        EXPECT_EQ(html.find("http://"), std::string::npos);
        EXPECT_EQ(html.find("https://"), std::string::npos);
        EXPECT_NE(html.find("window.PTM_WEB_LAYOUT = \"" + std::string(layout) + "\""), std::string::npos);
        EXPECT_NE(html.find("PtmWebRti"), std::string::npos);       // webrti.js is in
        EXPECT_NE(html.find("class Viewer2d"), std::string::npos);  // and viewer2d.js
        EXPECT_TRUE(isWebViewerPage(html));
        // The layout script comes before the viewer's scripts, which read it.
        EXPECT_LT(html.find("PTM_WEB_LAYOUT"), html.find("PtmWebRti"));
    }
    EXPECT_THROW(webViewerPage("zoomify"), ptm::Error);
    EXPECT_FALSE(isWebViewerPage("<html>someone else's</html>"));
}

TEST(WebPage, DetectsTheLayoutAndWritesIndexHtml) {
    const ptm::test::TempDir dir("viewer");
    EXPECT_EQ(webLayoutOf(dir.path.string()), "image");
    dir.write("plane_0.dzi", "x");
    EXPECT_EQ(webLayoutOf(dir.path.string()), "deepzoom");
    dir.write("plane_0.tzi", "x");
    EXPECT_EQ(webLayoutOf(dir.path.string()), "tarzoom");
    dir.write("planes.tzi", "x");
    EXPECT_EQ(webLayoutOf(dir.path.string()), "itarzoom");
    const std::string written = writeWebViewerPage(dir.path.string());
    EXPECT_EQ(written, (dir.path / "index.html").string());
    std::ifstream in(written, std::ios::binary);
    const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(html, webViewerPage("itarzoom"));
    EXPECT_EQ(writeWebViewerPage(dir.path.string(), "image"), written);  // an explicit layout wins
    std::ifstream again(written, std::ios::binary);
    EXPECT_NE(std::string((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>()).find("\"image\""),
              std::string::npos);
}

namespace {

std::string exchange(int port, const std::string& request) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(std::uint16_t(port));
    if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        close(fd);
        return "connect failed";
    }
    send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    std::string reply;
    char buf[4096];
    for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, std::size_t(n));
    close(fd);
    return reply;
}

}  // namespace

TEST(ViewerServer, ServesOverTcpUntilStopped) {
    const ptm::test::TempDir dir("viewer");
    dir.write("index.html", "page");
    StaticServer server(dir.path.string(), 0);
    ASSERT_GT(server.port(), 0);
    std::atomic<bool> stop{false};
    std::thread thread([&] { server.run(stop); });
    const std::string reply = exchange(server.port(), "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    EXPECT_EQ(reply.rfind("HTTP/1.1 200 OK", 0), 0u) << reply;
    EXPECT_EQ(reply.substr(reply.size() - 4), "page");
    // A request head beyond the 8 KiB bound is refused, not buffered without end.
    EXPECT_EQ(exchange(server.port(), "GET /" + std::string(9000, 'a') + " HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 431", 0),
              0u);
    stop = true;
    thread.join();  // returns within ~100 ms of the flag
}

TEST(ViewerServer, RejectsBadFoldersAndPorts) {
    EXPECT_THROW(StaticServer("/nonexistent/folder", 0), ptm::Error);
    const ptm::test::TempDir dir("viewer");
    EXPECT_THROW(StaticServer(dir.path.string(), 70000), ptm::Error);
}
