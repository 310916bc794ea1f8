// SPDX-License-Identifier: Apache-2.0
// ptmkit view FILE [--out DIR] [--serve PORT] [--inline]: writes a self-contained WebGL2 viewer
// folder for a PTM or an HSH .rti (index.html, the scripts, the coefficients as lossless PNGs)
// and optionally serves it on 127.0.0.1. The web assets are embedded in this binary (viewer/).
// viewer/CMakeLists.txt links ptmkit_viewer into the tool and defines PTMKIT_HAVE_VIEWER; a build
// without viewer/ (-DPTMKIT_WITH_VIEWER=OFF) simply has no `view` command.
#ifdef PTMKIT_HAVE_VIEWER
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include "file_plan.hpp"
#include "inputs.hpp"
#include "image_save.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/photo_io/writer.hpp"
#include "ptm/rti.hpp"
#include "ptm/web_rti.hpp"
#include "viewer/static_server.hpp"
#include "viewer/textures.hpp"
#include "viewer/web_page.hpp"

namespace ptmkit {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> gStop{false};  // lock-free, so the signal handler may set it
void onSignal(int) { gStop.store(true); }

void writeBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
    ptm::writeFileAtomically(path.string(), bytes);
}
void writeText(const fs::path& path, const std::string& text) {
    writeBytes(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}

int servePort(const Args& args) {
    if (!args.has("serve")) return -1;
    const int port = args.getInt("serve", 0);
    if (port < 0 || port > 65535) throw UsageError("--serve: port " + std::to_string(port) + " is outside 0..65535");
    return port;
}

// Serves `folder` on 127.0.0.1:port until Ctrl-C, with `overrides` answered from memory.
int serveFolder(const Args& args, const std::string& folder, int port, viewer::Overrides overrides = {}) {
    viewer::StaticServer server(folder, port, std::move(overrides));
    struct sigaction sa {};
    sa.sa_handler = onSignal;  // no SA_RESTART: poll() wakes up with EINTR
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::printf("serving http://127.0.0.1:%d/ (Ctrl-C stops)\n", server.port());
    std::fflush(stdout);
    server.run(gStop);
    if (!args.quiet()) std::printf("stopped\n");
    return 0;
}

// A published web RTI folder (DIR or DIR/info.json): the 2D page. Served from memory with
// --serve (the folder is not touched); otherwise written as DIR/index.html, replacing only a
// page of ours.
int viewWebFolder(const Args& args, const fs::path& folder) {
    if (args.has("out") || args.has("inline"))
        throw UsageError("--out and --inline are for .ptm/.rti files; a web folder is viewed in place");
    // The core's checks of info.json and the layout's index files: a clear error here, not in the page.
    const std::string layout = ptm::webLayoutName(ptm::readWebRtiInfo(folder.string()).layout);
    std::error_code ec;
    const int port = servePort(args);
    if (port >= 0) {
        const std::string page = viewer::webViewerPage(layout);
        return serveFolder(args, folder.string(), port, {{"/index.html", {page.begin(), page.end()}}});
    }
    const fs::path index = folder / "index.html";
    if (fs::exists(index, ec)) {
        const std::vector<std::uint8_t> head = ptm::readFileBytes(index.string());
        if (!viewer::isWebViewerPage(std::string(head.begin(), head.end())))
            throw ptm::Error("holds a page that ptmkit did not write; not replaced (use --serve, which writes nothing)",
                             index.string(), "index.html");
    }
    viewer::writeWebViewerPage(folder.string(), layout);
    if (!args.quiet())
        std::printf("wrote %s (%s layout); open it through a web server, e.g. ptmkit view %s --serve 8080\n",
                    index.string().c_str(), layout.c_str(), folder.string().c_str());
    return 0;
}

int runView(const Args& args) {
    args.expectPositionals(1, "FILE");
    const std::string input = args.positionals()[0];
    std::error_code ec;
    if (fs::is_directory(input, ec)) return viewWebFolder(args, fs::path(input));
    if (fs::path(input).filename() == "info.json") {
        const fs::path parent = fs::path(input).parent_path();
        return viewWebFolder(args, parent.empty() ? fs::path(".") : parent);
    }
    const fs::path out = args.get("out", fs::path(input).stem().string() + "-viewer");
    const bool inlineTextures = args.has("inline");
    const int port = servePort(args);

    const ptm::Exec exec = makeExec(args);
    const viewer::ViewerTextures textures = inputTypeFor(input) == InputType::Rti
                                                ? viewer::packTextures(ptm::readRti(input), exec)
                                                : viewer::packTextures(loadPtm(input, args), exec);
    if (textures.maxError > 0 && !args.quiet())
        std::fprintf(stderr, "ptmkit view: note: coefficients quantised to 8 bits (largest error %.3g)\n",
                     double(textures.maxError));

    // The fixed names written into DIR: none of them may be the input.
    FilePlan files;
    files.input(input, "FILE");
    auto layerName = [](std::size_t l) { return "coeff" + std::to_string(l) + ".png"; };
    std::vector<std::string> written{"ptm.js"};
    if (!inlineTextures) {
        for (std::size_t l = 0; l < textures.layers.size(); ++l) written.push_back(layerName(l));
        written.push_back("normals.png");
        if (!textures.material.empty()) written.push_back("material.png");
    }
    for (const viewer::Asset& a : viewer::webAssets()) written.push_back(a.name);
    for (const std::string& name : written) files.outputInFolder(out.string(), name, "--out", kFolderFileOutput);
    files.check();

    fs::create_directories(out, ec);
    if (ec) throw ptm::Error("cannot create the folder: " + ec.message(), out.string(), "out");
    std::vector<std::string> layerUrls;
    for (std::size_t l = 0; l < textures.layers.size(); ++l) {
        const std::string name = layerName(l);
        auto png = ptm::photo_io::encodePng(textures.width, textures.height, 3, 8, textures.layers[l].rgb.data());
        if (inlineTextures) {
            layerUrls.push_back(viewer::pngDataUrl(png));
        } else {
            writeBytes(out / name, png);
            layerUrls.push_back(name);
        }
    }
    auto normalsPng = ptm::photo_io::encodePng(textures.width, textures.height, 3, 16, textures.normals.data());
    std::string normalsUrl = "normals.png";
    if (inlineTextures)
        normalsUrl = viewer::pngDataUrl(normalsPng);
    else
        writeBytes(out / normalsUrl, normalsPng);
    std::string materialUrl;  // base colour + roughness (RGBA), for the page's material view
    if (!textures.material.empty()) {
        auto materialPng = ptm::photo_io::encodePng(textures.width, textures.height, 4, 8, textures.material.data());
        materialUrl = inlineTextures ? viewer::pngDataUrl(materialPng) : "material.png";
        if (!inlineTextures) writeBytes(out / materialUrl, materialPng);
    }
    writeText(out / "ptm.js", viewer::metadataScript(textures, fs::path(input).filename().string(), layerUrls,
                                                     normalsUrl, materialUrl));
    for (const viewer::Asset& a : viewer::webAssets())
        writeBytes(out / a.name, std::vector<std::uint8_t>(a.data, a.data + a.size));
    if (!args.quiet()) std::printf("wrote the viewer of %s to %s\n", input.c_str(), out.string().c_str());

    if (port < 0) {
        if (!args.quiet())
            std::printf(
                "open it through a web server (browsers block file:// reads unless exported with --inline), "
                "e.g. ptmkit view %s --out %s --serve 8080\n",
                input.c_str(), out.string().c_str());
        return 0;
    }
    return serveFolder(args, out.string(), port);
}

Command makeViewCommand() {
    return Command{
        "view",
        "write (and serve) a WebGL2 viewer: a PTM or HSH .rti on 3D objects, a web RTI folder in 2D",
        "ptmkit view FILE.ptm|FILE.rti [--out DIR] [--serve PORT] [--inline]\n"
        "ptmkit view DIR|DIR/info.json [--serve PORT]\n\n"
        "A web RTI folder (info.json + JPEG planes, image/deepzoom/tarzoom/itarzoom, as ptmkit publish\n"
        "and relight write it) opens in the 2D viewer: pan, zoom, tiles fetched on demand, the light.\n"
        "With --serve its page is served from memory (the folder is not written); without, it is\n"
        "written as DIR/index.html (only replacing a page of ours). For a texture file:\n"
        "Writes DIR (default FILE-viewer) with index.html, the scripts and the coefficients as lossless\n"
        "PNG textures; everything is local, nothing is fetched from the network. Page parameters:\n"
        "?light=x,y,z&object=plane|sphere|cylinder|torus&mode=default|diffuse-gain|specular|normals\n"
        "&repeat=N&split=F&compare=material&view=flat (see viewer/README.md; compare=material shows the\n"
        "PTM's PBR maps, as ptmkit material makes them, right of the split).",
        {
            {"out", true, "folder to write (created; our files in it are replaced)", "DIR", 'o'},
            {"serve", true, "then serve DIR on 127.0.0.1:PORT until Ctrl-C (0 = any free port)", "PORT"},
            {"inline", false, "put the textures inside ptm.js, so index.html also works from file://"},
        },
        runView,
    };
}

}  // namespace

PTMKIT_COMMAND(makeViewCommand)

}  // namespace ptmkit

#endif  // PTMKIT_HAVE_VIEWER
