// SPDX-License-Identifier: Apache-2.0
#include "file_plan.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <optional>

#include "cli.hpp"
#include "inputs.hpp"

namespace ptmkit {

const OutputKind kPtmOutput{{"ptm", "exr", "tif", "tiff"}};
const OutputKind kPtmFileOutput{{"ptm"}};
const OutputKind kRtiOutput{{"rti"}};
const OutputKind kReflectanceOutput{{"ptm", "rti", "exr", "tif", "tiff"}};
const OutputKind kImageOutput{{"png", "ppm", "pgm", "pfm", "exr", "tif", "tiff"}};
const OutputKind kFloatImageOutput{{"pfm", "exr", "tif", "tiff"}};
const OutputKind kLpOutput{{"lp"}};
const OutputKind kFolderFileOutput{{"png", "ptm", "js", "html"}};

namespace {

// What identifies a file: its resolved path, and its device + inode when it exists.
struct Identity {
    std::string resolved;
    std::optional<std::pair<dev_t, ino_t>> inode;
};

Identity identify(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    Identity id;
    fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
    id.resolved = (ec ? fs::absolute(path).lexically_normal() : p).string();
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) id.inode = std::make_pair(st.st_dev, st.st_ino);
    return id;
}

bool sameFile(const Identity& a, const Identity& b) {
    return a.resolved == b.resolved || (a.inode && b.inode && *a.inode == *b.inode);
}

std::string listOf(const OutputKind& kind) {
    std::string s;
    for (std::size_t i = 0; i < kind.extensions.size(); ++i)
        s += (i == 0 ? "." : i + 1 == kind.extensions.size() ? " or ." : ", .") + kind.extensions[i];
    return s;
}

}  // namespace

void FilePlan::input(const std::string& path, const std::string& role) { inputs_.push_back({path, role, nullptr}); }

void FilePlan::output(const std::string& path, const std::string& option, const OutputKind& kind) {
    outputs_.push_back({path, option, &kind});
}

void FilePlan::outputInFolder(const std::string& folder, const std::string& name, const std::string& option,
                              const OutputKind& kind) {
    outputs_.push_back({(std::filesystem::path(folder) / name).string(), option, &kind, true});
}

namespace {
void checkExtension(const std::string& path, const std::string& option, const OutputKind& kind) {
    const std::string ext = fileExtension(path);
    for (const auto& e : kind.extensions)
        if (e == ext) return;
    throw UsageError(option + " '" + path + "': " + option + " writes " + listOf(kind) +
                     (ext.empty() ? " (the name has no extension)" : ", not ." + ext));
}
}  // namespace

void FilePlan::check() const {
    std::vector<Identity> in, out;
    for (const auto& e : inputs_) in.push_back(identify(e.path));
    for (const auto& e : outputs_) out.push_back(identify(e.path));
    for (std::size_t o = 0; o < outputs_.size(); ++o) {
        for (std::size_t i = 0; i < inputs_.size(); ++i)
            if (sameFile(out[o], in[i]))
                throw UsageError(outputs_[o].label + " '" + outputs_[o].path + "' is the same file as the input " +
                                 inputs_[i].label + " '" + inputs_[i].path +
                                 "': an output never replaces an input (choose another name)");
        for (std::size_t p = 0; p < o; ++p)
            if (sameFile(out[o], out[p]))
                throw UsageError(outputs_[o].label + " '" + outputs_[o].path + "' and " + outputs_[p].label + " '" +
                                 outputs_[p].path + "' are the same file: each output needs its own name");
    }
    for (const auto& o : outputs_) checkExtension(o.path, o.label, *o.kind);
    for (const auto& o : outputs_)
        if (!o.folderMade) checkOutputFolder(o.path);
}

}  // namespace ptmkit
