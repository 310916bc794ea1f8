// SPDX-License-Identifier: Apache-2.0
// Binary PGM/PPM (P5/P6) photos, any maxval scaled to the full 8- or 16-bit range.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>

#include "codecs.hpp"
#include "ptm/error.hpp"

namespace ptm::photo_io::detail {
namespace {

class PnmReader : public ImageReader {
public:
    explicit PnmReader(Input in) : in_(std::move(in)), file_(in_.file.get()) {
        const std::string& path = in_.path;
        path_ = path;
        char magic[3] = {};
        if (std::fread(magic, 1, 2, file_) != 2 || magic[0] != 'P' || (magic[1] != '5' && magic[1] != '6'))
            throw ptm::Error("not a binary PGM/PPM file (P5/P6)", path);
        channels_ = magic[1] == '6' ? 3 : 1;
        const long w = number(), h = number(), maxval = number();
        if (w < 1 || h < 1 || w > 65536 || h > 65536 || maxval < 1 || maxval > 65535)
            throw ptm::Error("bad PNM header", path);
        std::fgetc(file_);  // the one whitespace before the samples
        width_ = int(w), height_ = int(h), maxval_ = int(maxval);
        type_ = maxval > 255 ? ptm::SampleType::U16 : ptm::SampleType::U8;
        // Uncompressed: the file must hold every sample its header declares (checked before a
        // caller allocates the picture).
        const long at = std::ftell(file_);
        const std::uint64_t left = at < 0 || std::uint64_t(at) > in_.size ? 0 : in_.size - std::uint64_t(at);
        if (left / rowBytes() < std::uint64_t(height_))
            throw ptm::Error("truncated PNM data: " + std::to_string(w) + " x " + std::to_string(h) + " needs " +
                                 std::to_string(rowBytes() * std::uint64_t(h)) + " bytes, the file holds " +
                                 std::to_string(left),
                             path);
    }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || next_ + rows > height_) throw ptm::Error("read past the last row", path_);
        const std::size_t n = std::size_t(rows) * rowBytes();
        if (std::fread(dst, 1, n, file_) != n) throw ptm::Error("truncated PNM data", path_);
        next_ += rows;
        const std::size_t samples = n / (type_ == ptm::SampleType::U16 ? 2 : 1);
        if (type_ == ptm::SampleType::U16) {
            auto* s = static_cast<std::uint8_t*>(dst);
            for (std::size_t i = 0; i < samples; ++i) {
                const std::uint32_t v = (std::uint32_t(s[2 * i]) << 8 | s[2 * i + 1]) * 65535u / std::uint32_t(maxval_);
                const std::uint16_t v16 = std::uint16_t(std::min<std::uint32_t>(v, 65535));
                std::memcpy(s + 2 * i, &v16, 2);
            }
        } else if (maxval_ != 255) {
            auto* s = static_cast<std::uint8_t*>(dst);
            for (std::size_t i = 0; i < samples; ++i) s[i] = std::uint8_t(std::min(255, s[i] * 255 / maxval_));
        }
    }

private:
    long number() {
        int c = std::fgetc(file_);
        while (c == '#' || std::isspace(c)) {
            if (c == '#')
                while (c != '\n' && c != EOF) c = std::fgetc(file_);
            c = std::fgetc(file_);
        }
        long v = 0;
        int digits = 0;
        while (c >= '0' && c <= '9' && digits < 7) v = v * 10 + (c - '0'), c = std::fgetc(file_), ++digits;
        if (digits == 0) throw ptm::Error("bad PNM header", path_);
        std::ungetc(c, file_);
        return v;
    }
    Input in_;
    std::FILE* file_;  // in_.file
    int maxval_ = 255, next_ = 0;
};

}  // namespace

std::unique_ptr<ImageReader> openPnm(Input in) { return std::make_unique<PnmReader>(std::move(in)); }

}  // namespace ptm::photo_io::detail
