// JPEG photos through libjpeg: RGB or gray, EXIF orientation applied, data warnings are errors.
#include <algorithm>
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

class JpegReader : public ImageReader {
public:
    explicit JpegReader(const std::string& path) : file_(openFile(path)) {
        path_ = path;
        cinfo_.err = jpeg_std_error(&err_.mgr);
        err_.mgr.error_exit = jpegErrorExit;
        err_.mgr.emit_message = jpegMessage;
        jpeg_create_decompress(&cinfo_);
        if (setjmp(err_.jump)) fail();
        jpeg_stdio_src(&cinfo_, file_.get());
        jpeg_save_markers(&cinfo_, JPEG_APP0 + 1, 0xffff);
        jpeg_read_header(&cinfo_, TRUE);
        for (auto* m = cinfo_.marker_list; m; m = m->next)
            if (m->marker == JPEG_APP0 + 1) orientation_ = std::max(orientation_, exifOrientation(m->data, m->data_length));
        if (cinfo_.jpeg_color_space == JCS_CMYK || cinfo_.jpeg_color_space == JCS_YCCK)
            throw ptm::Error("CMYK JPEG photos are not supported", path);
        cinfo_.out_color_space = cinfo_.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
        // The accurate integer IDCT and libjpeg's default (fancy) upsampling: the samples djpeg
        // gives, whatever the library's speed defaults.
        cinfo_.dct_method = JDCT_ISLOW;
        jpeg_start_decompress(&cinfo_);
        width_ = int(cinfo_.output_width), height_ = int(cinfo_.output_height), channels_ = cinfo_.output_components;
    }
    ~JpegReader() override { jpeg_destroy_decompress(&cinfo_); }
    int orientation() const { return orientation_; }
    void readRows(void* dst, int rows) override {
        if (rows < 0 || int(cinfo_.output_scanline) + rows > height_) throw ptm::Error("read past the last row", path_);
        if (setjmp(err_.jump)) fail();
        auto* p = static_cast<JSAMPLE*>(dst);
        for (int r = 0; r < rows;) {
            JSAMPROW row[4];
            const int n = std::min(4, rows - r);
            for (int k = 0; k < n; ++k) row[k] = p + std::size_t(r + k) * rowBytes();
            r += int(jpeg_read_scanlines(&cinfo_, row, JDIMENSION(n)));
        }
        // Up to the end marker, so damage after the last row's data is reported as well.
        if (int(cinfo_.output_scanline) == height_) jpeg_finish_decompress(&cinfo_);
    }

private:
    [[noreturn]] void fail() { throw ptm::Error(std::string("corrupt JPEG: ") + err_.message, path_); }
    File file_;
    jpeg_decompress_struct cinfo_{};
    JpegError err_{};
    int orientation_ = 1;
};

}  // namespace

std::unique_ptr<ImageReader> openJpeg(const std::string& path) {
    auto r = std::make_unique<JpegReader>(path);
    const int o = r->orientation();
    if (o > 1) return wholeImage(std::move(r), o);  // rotation needs the whole picture
    return r;
}

}  // namespace ptm::photo_io::detail
