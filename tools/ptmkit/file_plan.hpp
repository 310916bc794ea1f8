// SPDX-License-Identifier: Apache-2.0
#pragma once
// Every command names all the files it reads and writes in a FilePlan before doing any work:
// outputs are checked for an extension their option writes and an existing folder, and no
// output may be the same file as an input or as another output (docs/cli.md, "Inputs are
// never outputs").

#include <string>
#include <vector>

namespace ptmkit {

/// The extensions an output option writes (lower case, without the dot), in the order a
/// message lists them.
struct OutputKind {
    std::vector<std::string> extensions;
};
/// A PTM: .ptm, or a coefficient image .exr/.tif (inputs.hpp).
extern const OutputKind kPtmOutput;
/// A .ptm file only.
extern const OutputKind kPtmFileOutput;
/// An HSH .rti file.
extern const OutputKind kRtiOutput;
/// A PTM (as kPtmOutput) or an HSH .rti.
extern const OutputKind kReflectanceOutput;
/// A picture (image_save.hpp): .png .ppm .pgm .pfm .exr .tif .tiff.
extern const OutputKind kImageOutput;
/// A float picture: .pfm .exr .tif .tiff.
extern const OutputKind kFloatImageOutput;
/// A light file: .lp.
extern const OutputKind kLpOutput;
/// The fixed names `view` and `demo` write into their folder: .png .ptm .js .html.
extern const OutputKind kFolderFileOutput;

class FilePlan {
public:
    /// A file the command reads; `role` names it in messages ("photo", "example", ".lp").
    void input(const std::string& path, const std::string& role);
    /// A file the command writes through option `option` (as the user spells it: "-o",
    /// "--map", "OUT"), of one of the types `kind` lists.
    void output(const std::string& path, const std::string& option, const OutputKind& kind);
    /// A file of a fixed name the command writes into `folder`, a folder it creates itself
    /// (`view --out`, `demo --out`): checked like output() except that the folder need not exist.
    void outputInFolder(const std::string& folder, const std::string& name, const std::string& option,
                        const OutputKind& kind);
    /// Called before any work. UsageError naming both paths when an output is the same file as
    /// an input or another output: the same path (after resolving symlinks and '..') or the
    /// same device and inode (hard links). Then UsageError when an output's extension is not
    /// one its option writes (listing them), ptm::Error when its folder does not exist.
    void check() const;

private:
    struct Entry {
        std::string path, label;
        const OutputKind* kind = nullptr;
        bool folderMade = false;  // the command creates the file's folder
    };
    std::vector<Entry> inputs_, outputs_;
};

}  // namespace ptmkit
