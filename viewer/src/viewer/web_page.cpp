// SPDX-License-Identifier: Apache-2.0
#include "viewer/web_page.hpp"

#include <filesystem>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"

namespace ptmkit::viewer {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGenerator = "<meta name=\"generator\" content=\"ptmkit viewer2d\">";

std::string assetText(const std::string& name) {
    for (const Asset& a : webAssets2d())
        if (name == a.name) return std::string(reinterpret_cast<const char*>(a.data), a.size);
    throw ptm::Error("the 2D viewer asset is not embedded", name, "asset");
}

}  // namespace

std::string webLayoutOf(const std::string& folder) {
    const fs::path dir(folder);
    std::error_code ec;
    if (fs::is_regular_file(dir / "planes.tzi", ec)) return "itarzoom";
    if (fs::is_regular_file(dir / "plane_0.tzi", ec)) return "tarzoom";
    if (fs::is_regular_file(dir / "plane_0.dzi", ec)) return "deepzoom";
    return "image";
}

std::string webViewerPage(const std::string& layout) {
    if (layout != "image" && layout != "deepzoom" && layout != "tarzoom" && layout != "itarzoom")
        throw ptm::Error("\"" + layout + "\" is not one of image, deepzoom, tarzoom, itarzoom", {}, "layout");
    std::string html = assetText("viewer2d.html");
    // Inline each <script src="X"></script>: the page is one file, which any static server serves.
    for (const char* script : {"webrti.js", "viewer2d.js"}) {
        const std::string tag = std::string("<script src=\"") + script + "\"></script>";
        const std::size_t at = html.find(tag);
        std::string code = assetText(script);
        if (at == std::string::npos || code.find("</script") != std::string::npos)
            throw ptm::Error("cannot inline the script into viewer2d.html", script, "asset");
        html.replace(at, tag.size(), "<script>\n" + code + "</script>");
    }
    const std::string tag = "<script>\n";
    html.insert(html.find(tag), "<script>window.PTM_WEB_LAYOUT = \"" + layout + "\";</script>\n");
    return html;
}

std::string writeWebViewerPage(const std::string& folder, const std::string& layout) {
    const std::string html = webViewerPage(layout.empty() ? webLayoutOf(folder) : layout);
    const std::string path = (fs::path(folder) / "index.html").string();
    ptm::writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(html.data()), html.size()));
    return path;
}

bool isWebViewerPage(const std::string& html) { return html.substr(0, 1024).find(kGenerator) != std::string::npos; }

}  // namespace ptmkit::viewer
