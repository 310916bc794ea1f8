// SPDX-License-Identifier: Apache-2.0
#include "ptm/image.hpp"

#include <string>

#include "ptm/error.hpp"

namespace ptm {

ImageView ImageView::packed(const void* data, int width, int height, int channels, SampleType type,
                            ChannelOrder order) {
    ImageView v;
    v.data = data;
    v.width = width;
    v.height = height;
    v.channels = channels;
    v.type = type;
    v.order = order;
    v.rowStride = 0;
    return v;
}

ImageView ImageView::rows(int y0, int count) const {
    if (y0 < 0 || count < 0 || y0 + count > height)
        throw Error("rows " + std::to_string(y0) + ".." + std::to_string(y0 + count) + " outside an image of " +
                    std::to_string(height) + " rows");
    ImageView v = *this;
    v.rowStride = stride();
    v.data = static_cast<const std::uint8_t*>(data) + std::ptrdiff_t(y0) * stride();
    v.height = count;
    return v;
}

}  // namespace ptm
