// SPDX-License-Identifier: Apache-2.0
#include "register.hpp"

#include <mutex>

#include <OpenImageIO/imageio.h>

#include "ptm/version.hpp"
#include "ptm_imageio.hpp"

namespace ptmkit::oiio_ptm {

const char* libraryVersion() { return "ptmkit " PTMKIT_VERSION_STRING; }

void registerPtmFormat() {
    static std::once_flag once;
    std::call_once(once, [] {
        // OIIO keeps the pointers: the lists must live as long as the process.
        static const char* inputExtensions[] = {PTMKIT_PTM_INPUT_EXTENSIONS};
        static const char* outputExtensions[] = {PTMKIT_PTM_OUTPUT_EXTENSIONS};
        OIIO::declare_imageio_format(kFormatName, &createInput, inputExtensions, &createOutput, outputExtensions,
                                     libraryVersion());
    });
}

}  // namespace ptmkit::oiio_ptm
