// What the ptmkit tool adds to every web RTI publication besides the core's files. The viewer
// adds its index.html here (ptm::PublishOptions::addFiles and extraNames).
#include "cli.hpp"
#include "ptm/web_rti.hpp"

namespace ptmkit {

ptm::PublishOptions publicationExtras(const Args&) { return {}; }

}  // namespace ptmkit
