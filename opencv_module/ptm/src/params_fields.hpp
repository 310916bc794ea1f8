// SPDX-License-Identifier: Apache-2.0
// The fields of the module's parameter structs, one table per struct in the order the public headers
// declare them. The core conversion (synthesis.cpp) and the Python binding (ptmkit_module.cpp) both
// expand these tables, and the checks below fail to compile when a table lists a field out of order or
// leaves one out (short of a bool that fits in padding: the Python test test_params_follow_the_header
// compares the binding's fields and defaults with the header). The header itself keeps the literal
// CV_PROP_RW lines: OpenCV's Python generator reads those.
//
// SynthesisParams: X(field, core member, conversion); the conversions are synthesis.cpp's.
#ifndef OPENCV_PTM_PARAMS_FIELDS_HPP
#define OPENCV_PTM_PARAMS_FIELDS_HPP

#include <cstddef>

#include "opencv2/ptm/fit.hpp"
#include "opencv2/ptm/relight.hpp"
#include "opencv2/ptm/synthesis.hpp"

#define CV_PTM_SYNTHESIS_PARAMS_FIELDS(X)         \
    X(blockSize, block, asIs)                     \
    X(overlap, overlap, asIs)                     \
    X(tolerance, tolerance, asIs)                 \
    X(seam, seam, seamMode)                       \
    X(feather, feather, asIs)                     \
    X(search, search, searchMode)                 \
    X(seed, seed, seedBits)                       \
    X(tileable, tileable, asIs)                   \
    X(wrapExample, wrapExample, asIs)             \
    X(featureSpace, features.space, featureSpace) \
    X(basis, features.basis, basis)               \
    X(colorWeight, features.colourWeight, asIs)   \
    X(canonicalSplit, features.canonical, asIs)   \
    X(preventVerbatim, preventVerbatim, asIs)     \
    X(verbatimRadius, verbatimRadius, asIs)       \
    X(errorFloor, errorFloor, asIs)

#define CV_PTM_RELIGHT_PARAMS_FIELDS(X) X(gain) X(kd) X(ks) X(exponent)

#define CV_PTM_FIT_PARAMS_FIELDS(X) X(imageWidth) X(planeHeight)

namespace cv {
namespace ptm {
namespace detail {

// A struct with the table's fields, of the struct's types in the table's order: it has the struct's
// layout exactly when the table lists every field in order (offsets and size compared below).
#define CV_PTM_MIRROR_FIELD(field, ...) decltype(Struct::field) field;
#define CV_PTM_SAME_OFFSET(field, ...) static_assert(offsetof(Mirror, field) == offsetof(Struct, field), #field);

#define CV_PTM_CHECK_TABLE(Name, FIELDS)                                                              \
    namespace check##Name {                                                                           \
        using Struct = Name;                                                                          \
        struct Mirror {                                                                               \
            FIELDS(CV_PTM_MIRROR_FIELD)                                                               \
        };                                                                                            \
        FIELDS(CV_PTM_SAME_OFFSET)                                                                    \
        static_assert(sizeof(Mirror) == sizeof(Struct), #Name ": a field is missing from its table"); \
    }

CV_PTM_CHECK_TABLE(SynthesisParams, CV_PTM_SYNTHESIS_PARAMS_FIELDS)
CV_PTM_CHECK_TABLE(RelightParams, CV_PTM_RELIGHT_PARAMS_FIELDS)
CV_PTM_CHECK_TABLE(FitParams, CV_PTM_FIT_PARAMS_FIELDS)

#undef CV_PTM_CHECK_TABLE
#undef CV_PTM_SAME_OFFSET
#undef CV_PTM_MIRROR_FIELD

}  // namespace detail
}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_PARAMS_FIELDS_HPP
