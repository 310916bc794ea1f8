// SPDX-License-Identifier: Apache-2.0
#pragma once
// A capture's photos streamed into a fit: all open at once, decoded a band of rows at a time, so
// memory is the fit's own plus two bands of each photo. The one streaming path of the ptmkit tool,
// the samples and the tests.

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/fit.hpp"
#include "ptm/photo_io/reader.hpp"

namespace ptm::photo_io {

/// Every photo of a capture, open (openImage) and read top to bottom.
class PhotoStack {
public:
    /// Opens the photos. ptm::Error naming the file when one cannot be opened or differs from the
    /// first in size, channels or sample depth; and for an empty list.
    explicit PhotoStack(const std::vector<std::string>& paths);
    ~PhotoStack();
    PhotoStack(const PhotoStack&) = delete;
    PhotoStack& operator=(const PhotoStack&) = delete;

    int width() const;
    int height() const;
    int channels() const;
    ptm::SampleType type() const;
    std::size_t size() const;

private:
    friend void streamPhotos(PhotoStack&, const ptm::Exec&,
                             const std::function<void(std::span<const ptm::ImageView>, int)>&, int);
    std::vector<std::unique_ptr<ImageReader>> readers_;
};

/// Rows of each photo decoded per band unless told otherwise.
inline constexpr int kStreamRows = 16;

/// Decodes the stack's photos band by band (`bandRows` rows, the last band shorter) and calls
/// consume(views, y0) once per band in order, views[i] holding rows [y0, y0 + rows) of photo i.
/// Decoding band k+1 (one task per photo) overlaps consuming band k, on exec.threads workers
/// (ptm::resolveThreads; at most one per photo plus one). consume runs on one thread at a time;
/// what it computes must not depend on which. exec.progress gets the fraction of rows consumed,
/// from the calling thread; returning false stops the stream with ptm::Cancelled. A decoding error
/// or an exception from consume stops the stream and is rethrown here. Reads each photo once:
/// a second pass needs a new stack.
void streamPhotos(PhotoStack& stack, const ptm::Exec& exec,
                  const std::function<void(std::span<const ptm::ImageView> views, int y0)>& consume,
                  int bandRows = kStreamRows);

}  // namespace ptm::photo_io
