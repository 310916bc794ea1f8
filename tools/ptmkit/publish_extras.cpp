// SPDX-License-Identifier: Apache-2.0
// What the ptmkit tool adds to every web RTI publication besides the core's files. The viewer
// adds its index.html here (ptm::PublishParams::addFiles and extraNames): the 2D page, which
// finds the layout from the planes written beside it.
#include "cli.hpp"
#include "ptm/web_rti.hpp"
#ifdef PTMKIT_HAVE_VIEWER
#include "viewer/web_page.hpp"
#endif

namespace ptmkit {

ptm::PublishParams publicationExtras(const Args&) {
    ptm::PublishParams o;
#ifdef PTMKIT_HAVE_VIEWER
    o.addFiles = [](const std::string& stagingDir) { viewer::writeWebViewerPage(stagingDir); };
    o.extraNames = {"index.html"};
#endif
    return o;
}

}  // namespace ptmkit
