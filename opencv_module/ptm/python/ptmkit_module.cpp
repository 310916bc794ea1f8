// SPDX-License-Identifier: Apache-2.0
// The Python module `ptmkit`: cv::ptm with the names, argument order, defaults and return values that
// OpenCV's Python generator (modules/python/src2/gen2.py) gives `cv2.ptm` for the CV_EXPORTS_W API,
// so code moves between the two unchanged. Thin glue: numpy <-> cv::Mat as cv2 converts them, one
// call into cv::ptm with the GIL released, cv::Exception -> ptmkit.error (like cv2.error).
//
// The generator's rules followed here:
//  - output arrays become return values (a tuple when several, the C++ return value first); an
//    OutputArray is also an optional input argument, placed before the first argument with a default
//    (or at the end): relight(coeffs, light[, dst[, mode[, ddepth[, params]]]]) -> dst;
//  - InputArray: a numpy array, HxW (1 channel) or HxWxC (C channels), of any strides;
//  - Size: a (w, h) pair; Vec3f: 3 numbers (tuple, list or array);
//  - CV_EXPORTS_W_SIMPLE structs: classes with their CV_PROP_RW fields as attributes;
//  - enum constants: module attributes.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "opencv2/ptm.hpp"
#include "params_fields.hpp"

namespace py = pybind11;

namespace {

// ---- numpy <-> cv::Mat ----

int depthOf(const py::dtype& dt) {
    const char kind = dt.kind();
    const auto size = dt.itemsize();
    if (kind == 'u' && size == 1) return CV_8U;
    if (kind == 'i' && size == 1) return CV_8S;
    if (kind == 'u' && size == 2) return CV_16U;
    if (kind == 'i' && size == 2) return CV_16S;
    if (kind == 'i' && size == 4) return CV_32S;
    if (kind == 'f' && size == 4) return CV_32F;
    if (kind == 'f' && size == 8) return CV_64F;
    if (kind == 'b') return CV_8U;  // cv2 takes bool arrays as 8-bit
    throw py::type_error("arrays of dtype " + std::string(py::str(py::handle(dt))) +
                         " are not supported (uint8, uint16, float32 and the other dtypes OpenCV has)");
}

/// Whether a Mat header can describe `a` without a copy: elements packed within a row, rows at a
/// positive stride that is a multiple of the element size.
bool matCompatible(const py::array& a) {
    const auto item = a.itemsize();
    const auto nd = a.ndim();
    const auto channels = nd == 3 ? a.shape(2) : 1;
    if (nd == 3 && channels > 1 && a.strides(2) != item) return false;
    if (nd >= 2 && a.shape(1) > 1 && a.strides(1) != item * channels) return false;
    if (nd >= 1 && a.shape(0) > 1 && (a.strides(0) <= 0 || a.strides(0) % item != 0)) return false;
    return true;
}

/// A numpy array as a Mat over the same memory (or over a packed copy when its strides do not fit a
/// Mat, e.g. every other column). `keep` holds the array the Mat points into.
cv::Mat toMat(const py::handle& obj, const char* name, py::object& keep) {
    if (!py::isinstance<py::array>(obj))
        throw py::type_error(std::string(name) + " must be a numpy array, got " +
                             std::string(py::str(obj.get_type().attr("__name__"))));
    py::array a = py::reinterpret_borrow<py::array>(obj);
    const int depth = depthOf(a.dtype());
    if (a.ndim() < 1 || a.ndim() > 3)
        throw py::value_error(std::string(name) + " must have 2 dimensions (HxW) or 3 (HxWxC), got " +
                              std::to_string(a.ndim()));
    if (a.ndim() == 3 && a.shape(2) > CV_CN_MAX)
        throw py::value_error(std::string(name) + " has " + std::to_string(a.shape(2)) + " channels, at most " +
                              std::to_string(CV_CN_MAX) + " are possible");
    if (!matCompatible(a)) a = py::module_::import("numpy").attr("ascontiguousarray")(a);
    keep = a;
    const int rows = int(a.shape(0));
    const int cols = a.ndim() >= 2 ? int(a.shape(1)) : 1;
    const int channels = a.ndim() == 3 ? int(a.shape(2)) : 1;
    const std::size_t step =
        rows > 1 ? std::size_t(a.strides(0)) : std::size_t(cols) * std::size_t(channels) * a.itemsize();
    return cv::Mat(rows, cols, CV_MAKETYPE(depth, channels), const_cast<void*>(a.data()), step);
}

py::dtype dtypeOf(int depth) {
    switch (depth) {
        case CV_8U:
            return py::dtype::of<std::uint8_t>();
        case CV_8S:
            return py::dtype::of<std::int8_t>();
        case CV_16U:
            return py::dtype::of<std::uint16_t>();
        case CV_16S:
            return py::dtype::of<std::int16_t>();
        case CV_32S:
            return py::dtype::of<std::int32_t>();
        case CV_32F:
            return py::dtype::of<float>();
        case CV_64F:
            return py::dtype::of<double>();
        default:
            throw std::logic_error("unexpected Mat depth " + std::to_string(depth));
    }
}

/// A Mat as a numpy array over the same memory (no copy): HxW for one channel, HxWxC otherwise;
/// the array keeps the Mat's buffer alive. An empty Mat becomes None, like in cv2.
py::object fromMat(const cv::Mat& m) {
    if (m.empty()) return py::none();
    auto* owner = new cv::Mat(m);
    py::capsule free(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
    const auto elem = py::ssize_t(m.elemSize1());
    std::vector<py::ssize_t> shape{m.rows, m.cols}, strides{py::ssize_t(m.step[0]), py::ssize_t(m.elemSize())};
    if (m.channels() > 1) {
        shape.push_back(m.channels());
        strides.push_back(elem);
    }
    return py::array(dtypeOf(m.depth()), shape, strides, m.data, free);
}

/// An output argument as cv2 handles it: None -> a new array; an array the result fits in -> filled in
/// place and returned itself (else a new array is returned, as cv2 does when it must reallocate).
struct OutArg {
    py::object given;
    py::object keep;
    cv::Mat mat;

    OutArg(const py::object& obj, const char* name) : given(obj) {
        if (!obj.is_none()) {
            if (!py::isinstance<py::array>(obj) || !py::reinterpret_borrow<py::array>(obj).writeable())
                throw py::type_error(std::string(name) + " must be a writable numpy array or None");
            mat = toMat(obj, name, keep);
            if (!keep.is(obj)) mat = cv::Mat();  // a copy would not reach the caller's array
        }
    }
    py::object result() const {
        if (!given.is_none() && !mat.empty() && mat.data == py::reinterpret_borrow<py::array>(given).data())
            return given;
        return fromMat(mat);
    }
};

/// A sequence of numpy arrays (the images of fitPTM / estimateLightsFromSphere).
std::vector<cv::Mat> toMatList(const py::handle& obj, const char* name, std::vector<py::object>& keep) {
    if (py::isinstance<py::array>(obj) || !py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
        throw py::type_error(std::string(name) + " must be a sequence (list or tuple) of numpy arrays");
    std::vector<cv::Mat> mats;
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
    for (std::size_t i = 0; i < seq.size(); ++i) {
        const std::string item = std::string(name) + "[" + std::to_string(i) + "]";
        keep.emplace_back();
        mats.push_back(toMat(seq[i], item.c_str(), keep.back()));
    }
    return mats;
}

cv::Vec3f toVec3f(const py::handle& obj) {
    const py::object values = py::module_::import("numpy").attr("asarray")(obj, "float32").attr("ravel")();
    const auto v = py::cast<std::vector<float>>(values.attr("tolist")());
    if (v.size() != 3) throw py::value_error("light must have 3 values (x, y, z), got " + std::to_string(v.size()));
    return {v[0], v[1], v[2]};
}

cv::Size toSize(const py::handle& obj) {
    std::vector<int> v;
    try {
        v = py::cast<std::vector<int>>(obj);
    } catch (const py::cast_error&) {
        throw py::type_error("size must be a (width, height) pair of integers");
    }
    if (v.size() != 2)
        throw py::value_error("size must be (width, height), got " + std::to_string(v.size()) + " values");
    return {v[0], v[1]};
}

// ---- errors ----

PyObject* ptmkitError = nullptr;

/// cv::Exception -> ptmkit.error with cv2.error's attributes (code, err, func, file, line, msg).
void raiseCvError(const cv::Exception& e) {
    py::object type = py::reinterpret_borrow<py::object>(ptmkitError);
    py::object error = type(e.what());
    error.attr("code") = e.code;
    error.attr("err") = e.err;
    error.attr("func") = e.func;
    error.attr("file") = e.file;
    error.attr("line") = e.line;
    error.attr("msg") = e.msg;
    PyErr_SetObject(ptmkitError, error.ptr());
}

/// Runs `f` without the GIL (the arrays it reads are kept alive by the caller).
template <class F>
void withoutGil(F&& f) {
    py::gil_scoped_release release;
    f();
}

}  // namespace

PYBIND11_MODULE(ptmkit, m) {
    m.doc() =
        "Polynomial Texture Maps (ptmkit's cv::ptm) for numpy/cv2 code: the functions of cv2.ptm, with the "
        "same names, arguments and return values. Images are BGR like cv2's; errors raise ptmkit.error.";
    ptmkitError = PyErr_NewException("ptmkit.error", PyExc_Exception, nullptr);
    m.attr("error") = py::handle(ptmkitError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const cv::Exception& e) {
            raiseCvError(e);
        }
    });

    // ---- enum constants ----
    // cv2 exports each constant of a namespace-level enum under its own name.
#define PTMKIT_CONSTANT(name) m.attr(#name) = int(cv::ptm::name)
    PTMKIT_CONSTANT(PTM_LRGB);
    PTMKIT_CONSTANT(PTM_RGB);
    PTMKIT_CONSTANT(PTM_FILE_AUTO);
    PTMKIT_CONSTANT(PTM_FILE_LRGB);
    PTMKIT_CONSTANT(PTM_FILE_RGB);
    PTMKIT_CONSTANT(PTM_FILE_JPEG_LRGB);
    PTMKIT_CONSTANT(RELIGHT_DEFAULT);
    PTMKIT_CONSTANT(RELIGHT_DIFFUSE_GAIN);
    PTMKIT_CONSTANT(RELIGHT_SPECULAR);
    PTMKIT_CONSTANT(RELIGHT_NORMALS);
    PTMKIT_CONSTANT(SEAM_CUT);
    PTMKIT_CONSTANT(SEAM_BLEND);
    PTMKIT_CONSTANT(SEARCH_FAST);
    PTMKIT_CONSTANT(SEARCH_BRUTE);
    PTMKIT_CONSTANT(FEATURE_ORTHONORMAL);
    PTMKIT_CONSTANT(FEATURE_RAW);
    PTMKIT_CONSTANT(FEATURE_APPEARANCE);
    PTMKIT_CONSTANT(BASIS_LEGENDRE);
    PTMKIT_CONSTANT(BASIS_DISK);
#undef PTMKIT_CONSTANT

    // ---- parameter structs: their fields from the tables of params_fields.hpp ----
#define PTMKIT_FIELD(field, ...) .def_readwrite(#field, &Params::field)
#define PTMKIT_REPR_FIELD(field, ...) \
    repr += std::string(repr.empty() ? "" : ", ") + #field "=" + py::str(py::cast(p.field)).cast<std::string>();
#define PTMKIT_PARAMS_CLASS(Name, FIELDS)                                                                         \
    {                                                                                                             \
        using Params = cv::ptm::Name;                                                                             \
        py::class_<Params>(m, #Name).def(py::init<>()) FIELDS(PTMKIT_FIELD).def("__repr__", [](const Params& p) { \
            std::string repr;                                                                                     \
            FIELDS(PTMKIT_REPR_FIELD)                                                                             \
            return "ptmkit." #Name "(" + repr + ")";                                                              \
        });                                                                                                       \
    }
    PTMKIT_PARAMS_CLASS(RelightParams, CV_PTM_RELIGHT_PARAMS_FIELDS)
    PTMKIT_PARAMS_CLASS(FitParams, CV_PTM_FIT_PARAMS_FIELDS)
    PTMKIT_PARAMS_CLASS(SynthesisParams, CV_PTM_SYNTHESIS_PARAMS_FIELDS)
#undef PTMKIT_PARAMS_CLASS
#undef PTMKIT_REPR_FIELD
#undef PTMKIT_FIELD
    using cv::ptm::FitParams;
    using cv::ptm::RelightParams;
    using cv::ptm::SynthesisParams;

    // ---- functions (signatures as gen2.py writes them in cv2's docstrings) ----
    m.def(
        "fitPTM",
        [](const py::object& images, const py::object& lightDirs, const py::object& coeffs, int format,
           const FitParams& params) {
            std::vector<py::object> keepImages;
            py::object keepLights;
            const std::vector<cv::Mat> list = toMatList(images, "images", keepImages);
            const cv::Mat lights = toMat(lightDirs, "lightDirs", keepLights);  // CV_32F or CV_64F
            OutArg out(coeffs, "coeffs");
            withoutGil([&] { cv::ptm::fitPTM(list, lights, out.mat, format, params); });
            return out.result();
        },
        py::arg("images"), py::arg("lightDirs"), py::arg("coeffs") = py::none(),
        py::arg("format") = int(cv::ptm::PTM_LRGB), py::arg("params") = FitParams(),
        "fitPTM(images, lightDirs[, coeffs[, format[, params]]]) -> coeffs");

    m.def(
        "relight",
        [](const py::object& coeffs, const py::object& light, const py::object& dst, int mode, int ddepth,
           const RelightParams& params) {
            py::object keep;
            const cv::Mat c = toMat(coeffs, "coeffs", keep);
            const cv::Vec3f l = toVec3f(light);
            OutArg out(dst, "dst");
            withoutGil([&] { cv::ptm::relight(c, l, out.mat, mode, ddepth, params); });
            return out.result();
        },
        py::arg("coeffs"), py::arg("light"), py::arg("dst") = py::none(),
        py::arg("mode") = int(cv::ptm::RELIGHT_DEFAULT), py::arg("ddepth") = int(CV_8U),
        py::arg("params") = RelightParams(), "relight(coeffs, light[, dst[, mode[, ddepth[, params]]]]) -> dst");

    m.def(
        "computeNormals",
        [](const py::object& coeffs, const py::object& normals) {
            py::object keep;
            const cv::Mat c = toMat(coeffs, "coeffs", keep);
            OutArg out(normals, "normals");
            withoutGil([&] { cv::ptm::computeNormals(c, out.mat); });
            return out.result();
        },
        py::arg("coeffs"), py::arg("normals") = py::none(), "computeNormals(coeffs[, normals]) -> normals");

    m.def(
        "synthesizePTM",
        [](const py::object& example, const py::object& size, const py::object& result, const SynthesisParams& params,
           const py::object& map) {
            py::object keep;
            const cv::Mat e = toMat(example, "example", keep);
            const cv::Size s = toSize(size);
            OutArg out(result, "result"), outMap(map, "map");
            withoutGil([&] { cv::ptm::synthesizePTM(e, s, out.mat, params, outMap.mat); });
            return py::make_tuple(out.result(), outMap.result());
        },
        py::arg("example"), py::arg("size"), py::arg("result") = py::none(), py::arg("params") = SynthesisParams(),
        py::arg("map") = py::none(), "synthesizePTM(example, size[, result[, params[, map]]]) -> result, map");

    m.def(
        "applySynthesisMap",
        [](const py::object& map, const py::object& src, const py::object& dst) {
            py::object keepMap, keepSrc;
            const cv::Mat mm = toMat(map, "map", keepMap), s = toMat(src, "src", keepSrc);
            OutArg out(dst, "dst");
            withoutGil([&] { cv::ptm::applySynthesisMap(mm, s, out.mat); });
            return out.result();
        },
        py::arg("map"), py::arg("src"), py::arg("dst") = py::none(), "applySynthesisMap(map, src[, dst]) -> dst");

    m.def(
        "readPTM",
        [](const std::string& path) {
            cv::Mat coeffs;
            withoutGil([&] { coeffs = cv::ptm::readPTM(path); });
            return fromMat(coeffs);
        },
        py::arg("path"), "readPTM(path) -> retval");

    m.def(
        "writePTM",
        [](const std::string& path, const py::object& coeffs, int fileFormat, int jpegQuality) {
            py::object keep;
            const cv::Mat c = toMat(coeffs, "coeffs", keep);
            withoutGil([&] { cv::ptm::writePTM(path, c, fileFormat, jpegQuality); });
        },
        py::arg("path"), py::arg("coeffs"), py::arg("fileFormat") = int(cv::ptm::PTM_FILE_AUTO),
        py::arg("jpegQuality") = 95, "writePTM(path, coeffs[, fileFormat[, jpegQuality]]) -> None");

    m.def(
        "estimateLightsFromSphere",
        [](const py::object& sphereImages, const py::object& sphereMask, const py::object& lightDirs) {
            std::vector<py::object> keepImages;
            py::object keepMask;
            const std::vector<cv::Mat> list = toMatList(sphereImages, "sphereImages", keepImages);
            const cv::Mat mask = toMat(sphereMask, "sphereMask", keepMask);
            OutArg out(lightDirs, "lightDirs");
            withoutGil([&] { cv::ptm::estimateLightsFromSphere(list, mask, out.mat); });
            return out.result();
        },
        py::arg("sphereImages"), py::arg("sphereMask"), py::arg("lightDirs") = py::none(),
        "estimateLightsFromSphere(sphereImages, sphereMask[, lightDirs]) -> lightDirs");

    m.def(
        "readLightPositions",
        [](const std::string& path, const py::object& lightDirs) {
            std::vector<cv::String> imageFiles;
            OutArg out(lightDirs, "lightDirs");
            withoutGil([&] { cv::ptm::readLightPositions(path, imageFiles, out.mat); });
            return py::make_tuple(py::cast(imageFiles), out.result());
        },
        py::arg("path"), py::arg("lightDirs") = py::none(),
        "readLightPositions(path[, lightDirs]) -> imageFiles, lightDirs");

    // ---- Relighter (an Algorithm, held like cv2 holds it: by its cv::Ptr, a std::shared_ptr) ----
    using cv::ptm::Relighter;
    py::class_<Relighter, std::shared_ptr<Relighter>>(m, "Relighter")
        .def(
            "relight",
            [](const Relighter& self, const py::object& light, const py::object& dst, int mode, int ddepth,
               const RelightParams& params) {
                const cv::Vec3f l = toVec3f(light);
                OutArg out(dst, "dst");
                withoutGil([&] { self.relight(l, out.mat, mode, ddepth, params); });
                return out.result();
            },
            py::arg("light"), py::arg("dst") = py::none(), py::arg("mode") = int(cv::ptm::RELIGHT_DEFAULT),
            py::arg("ddepth") = int(CV_8U), py::arg("params") = RelightParams(),
            "relight(light[, dst[, mode[, ddepth[, params]]]]) -> dst")
        .def("empty", &Relighter::empty, "empty() -> retval")
        .def("getDefaultName", &Relighter::getDefaultName, "getDefaultName() -> retval");

    m.def(
        "createRelighter",
        [](const py::object& coeffs) {
            py::object keep;
            const cv::Mat c = toMat(coeffs, "coeffs", keep);
            cv::Ptr<Relighter> r;
            withoutGil([&] { r = cv::ptm::createRelighter(c); });
            return std::shared_ptr<Relighter>(std::move(r));
        },
        py::arg("coeffs"), "createRelighter(coeffs) -> retval");
}
