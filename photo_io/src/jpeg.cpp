// SPDX-License-Identifier: Apache-2.0
// JPEG photos through libjpeg: RGB or gray, EXIF orientation applied, data warnings are errors.
#include <algorithm>
#include <climits>
#include <cstdint>
#include <csetjmp>
#include <cstddef>
#include <cstdio>  // before jpeglib.h, which uses size_t and FILE

#include <jpeglib.h>
#include <jerror.h>

#include "codecs.hpp"
#include "ptm/error.hpp"
#include "ptm/photo_io/exif.hpp"

namespace ptm::photo_io::detail {
namespace {

struct JpegError {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};
void jpegErrorExit(j_common_ptr cinfo) {
    auto* e = reinterpret_cast<JpegError*>(cinfo->err);
    (*cinfo->err->format_message)(cinfo, e->message);
    std::longjmp(e->jump, 1);
}
// Warnings (level -1) about the data — premature end, corrupt entropy data, bad markers — are
// errors for a photo: libjpeg would grey-fill the rest and a fit would use it silently. Only
// metadata oddities stay warnings; trace messages (level >= 0) are ignored.
void jpegMessage(j_common_ptr cinfo, int level) {
    if (level >= 0) return;
    const int code = cinfo->err->msg_code;
    if (code == JWRN_JFIF_MAJOR || code == JWRN_ADOBE_XFORM) return;
    jpegErrorExit(cinfo);
}

// The file read 64 KB at a time (jpeg_stdio_src reads 4 KB: 16 times the read calls, which
// cost when 50 photos of 1 MB are decoded). At the end of the file it does what
// jpeg_stdio_src does: an empty file is an error, a truncated one the JWRN_JPEG_EOF warning
// (an error here, jpegMessage) with an EOI marker inserted.
struct FileSource {
    jpeg_source_mgr pub;
    std::FILE* file;
    bool startOfFile;
    JOCTET buffer[64 * 1024];

    static FileSource& of(j_decompress_ptr cinfo) { return *reinterpret_cast<FileSource*>(cinfo->src); }
    static void init(j_decompress_ptr cinfo) { of(cinfo).startOfFile = true; }
    static boolean fill(j_decompress_ptr cinfo) {
        FileSource& s = of(cinfo);
        std::size_t n = std::fread(s.buffer, 1, sizeof s.buffer, s.file);
        if (n == 0) {
            if (s.startOfFile) ERREXIT(cinfo, JERR_INPUT_EMPTY);
            WARNMS(cinfo, JWRN_JPEG_EOF);
            s.buffer[0] = JOCTET(0xFF), s.buffer[1] = JOCTET(JPEG_EOI), n = 2;
        }
        s.pub.next_input_byte = s.buffer, s.pub.bytes_in_buffer = n, s.startOfFile = false;
        return TRUE;
    }
    static void skip(j_decompress_ptr cinfo, long count) {
        FileSource& s = of(cinfo);
        if (count <= 0) return;
        while (count > long(s.pub.bytes_in_buffer)) {
            count -= long(s.pub.bytes_in_buffer);
            fill(cinfo);
        }
        s.pub.next_input_byte += count, s.pub.bytes_in_buffer -= std::size_t(count);
    }
    static void term(j_decompress_ptr) {}

    explicit FileSource(std::FILE* f) : pub{}, file(f), startOfFile(true) {
        pub.init_source = init, pub.fill_input_buffer = fill, pub.skip_input_data = skip;
        pub.resync_to_restart = jpeg_resync_to_restart, pub.term_source = term;
    }
};

// libjpeg's decompressor, destroyed however the reader's constructor or life ends.
struct JpegDecompress {
    jpeg_decompress_struct cinfo{};
    bool created = false;
    JpegDecompress() = default;
    JpegDecompress(const JpegDecompress&) = delete;
    JpegDecompress& operator=(const JpegDecompress&) = delete;
    ~JpegDecompress() {
        if (created) jpeg_destroy_decompress(&cinfo);
    }
};

// The memory libjpeg may take for a multi-scan (progressive) picture's coefficients, which it
// holds whole before the first row: a bound scaled by the file, so a tiny file cannot ask for
// gigabytes (a photo's coefficients rarely take more than ~20 times its compressed bytes).
std::uint64_t jpegMemoryLimit(std::uint64_t fileBytes) { return (std::uint64_t(256) << 20) + 64 * fileBytes; }

class JpegReader : public ImageReader {
public:
    explicit JpegReader(Input in) : in_(std::move(in)), source_(std::make_unique<FileSource>(in_.file.get())) {
        const std::string& path = in_.path;
        path_ = path;
        jpeg_decompress_struct& cinfo = state_.cinfo;
        cinfo.err = jpeg_std_error(&err_.mgr);
        err_.mgr.error_exit = jpegErrorExit;
        err_.mgr.emit_message = jpegMessage;
        if (setjmp(err_.jump)) fail();
        jpeg_create_decompress(&cinfo);
        state_.created = true;
        cinfo.mem->max_memory_to_use =
            long(std::min<std::uint64_t>(jpegMemoryLimit(in_.size), std::uint64_t(LONG_MAX)));
        cinfo.src = &source_->pub;
        jpeg_save_markers(&cinfo, JPEG_APP0 + 1, 0xffff);
        jpeg_read_header(&cinfo, TRUE);
        for (auto* m = cinfo.marker_list; m; m = m->next)
            if (m->marker == JPEG_APP0 + 1)
                orientation_ = std::max(orientation_, exifOrientation(m->data, m->data_length));
        if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK)
            throw ptm::Error("CMYK JPEG photos are not supported", path);
        cinfo.out_color_space = cinfo.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
        // The accurate integer IDCT and libjpeg's default (fancy) upsampling: the samples djpeg
        // gives, whatever the library's speed defaults.
        cinfo.dct_method = JDCT_ISLOW;
        jpeg_start_decompress(&cinfo);
        width_ = int(cinfo.output_width), height_ = int(cinfo.output_height), channels_ = cinfo.output_components;
    }
    int orientation() const { return orientation_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || int(state_.cinfo.output_scanline) + rows > height_)
            throw ptm::Error("read past the last row", path_);
        if (setjmp(err_.jump)) fail();
        auto* p = static_cast<JSAMPLE*>(dst);
        for (int r = 0; r < rows;) {
            JSAMPROW row[4];
            const int n = std::min(4, rows - r);
            for (int k = 0; k < n; ++k) row[k] = p + std::size_t(r + k) * rowBytes();
            r += int(jpeg_read_scanlines(&state_.cinfo, row, JDIMENSION(n)));
        }
        // Up to the end marker, so damage after the last row's data is reported as well.
        if (int(state_.cinfo.output_scanline) == height_) jpeg_finish_decompress(&state_.cinfo);
    }

private:
    [[noreturn]] void fail() {
        if (err_.mgr.msg_code == JERR_NO_BACKING_STORE)  // jpegMemoryLimit reached
            throw ptm::Error("corrupt JPEG: a " + std::to_string(state_.cinfo.image_width) + " x " +
                                 std::to_string(state_.cinfo.image_height) +
                                 " multi-scan picture needs more memory than its " + std::to_string(in_.size) +
                                 " bytes justify",
                             path_);
        throw ptm::Error(std::string("corrupt JPEG: ") + err_.message, path_);
    }
    Input in_;
    std::unique_ptr<FileSource> source_;
    JpegError err_{};
    JpegDecompress state_;  // after err_ and source_, which it uses until destroyed
    int orientation_ = 1;
};

}  // namespace

std::unique_ptr<ImageReader> openJpeg(Input in) {
    auto r = std::make_unique<JpegReader>(std::move(in));
    const int o = r->orientation();
    if (o > 1) return wholeImage(std::move(r), o);  // rotation needs the whole picture
    return r;
}

}  // namespace ptm::photo_io::detail
