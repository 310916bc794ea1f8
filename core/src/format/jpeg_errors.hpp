// SPDX-License-Identifier: Apache-2.0
#pragma once
// The libjpeg error handling every JPEG codec of the core uses: error_exit must not return, so
// it longjmps back to the caller's setjmp (never exits the process, never throws through C
// frames); warnings (corrupt data libjpeg would patch over) are errors too; trace messages are
// dropped. Callers keep only POD locals in the function that calls setjmp.
#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

namespace ptm::detail {

struct JpegErrorManager {
    jpeg_error_mgr pub;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};

/// Installs `err` as cinfo's error manager (before jpeg_create_*).
void installJpegErrorManager(JpegErrorManager& err, j_common_ptr cinfo);

}  // namespace ptm::detail
