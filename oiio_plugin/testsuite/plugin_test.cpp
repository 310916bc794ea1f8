// SPDX-License-Identifier: Apache-2.0
// In-process tests of the ptm plugin: the module's exports, one-call registration, reading
// (relit, coefficients, options, query names, errors, many threads at once) and writing.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>

#include "fixtures.hpp"
#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"
#include "ptm_imageio.hpp"
#include "ptm_options.hpp"
#include "register.hpp"
#include "ptm_test/test_data.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace ptmkit::oiio_ptm;

namespace {

/// Fixtures written once for the whole suite, and the format registered in this process.
class Plugin : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        registerPtmFormat();
        dir_ = new fs::path(fs::temp_directory_path() / ("ptmkit-oiio-test-" + std::to_string(::getpid())));
        fs::remove_all(*dir_);
        test::makeFixtures(*dir_);
    }
    static void TearDownTestSuite() {
        fs::remove_all(*dir_);
        delete dir_;
    }
    static std::string path(const std::string& name) { return (*dir_ / name).string(); }

    /// Opens `name` (with `config`; from `io` when given, passed as the "oiio:ioproxy" hint, as
    /// OIIO 2.4's ImageInput::open drops its proxy argument when a config is given) and reads the
    /// whole image in its native type.
    template <class T>
    static std::vector<T> readAll(const std::string& name, const OIIO::ImageSpec& config = {},
                                  OIIO::ImageSpec* specOut = nullptr, OIIO::Filesystem::IOProxy* io = nullptr) {
        OIIO::ImageSpec hints = config;
        if (io) hints.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &io);
        auto in = OIIO::ImageInput::open(name, &hints);
        if (!in) {
            ADD_FAILURE() << "cannot open " << name << (io ? " from a proxy: " : ": ") << OIIO::geterror();
            return {};
        }
        if (io) {
            EXPECT_TRUE(in->supports("ioproxy"));
        }
        const OIIO::ImageSpec& spec = in->spec();
        std::vector<T> pixels(spec.image_pixels() * std::size_t(spec.nchannels));
        EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::BaseTypeFromC<T>::value, pixels.data()))
            << in->geterror();
        if (specOut) *specOut = spec;
        return pixels;
    }

    static fs::path* dir_;
};
fs::path* Plugin::dir_ = nullptr;

OIIO::ImageSpec config(std::initializer_list<std::pair<const char*, const char*>> hints) {
    OIIO::ImageSpec c;
    for (const auto& [k, v] : hints) c.attribute(k, v);
    return c;
}

// --- the module ------------------------------------------------------------------------------

TEST(Module, ExportsEveryPluginSymbol) {
    // OIIO drops a plugin silently when a symbol is missing or the version differs: check them all.
    void* h = dlopen(PTMKIT_OIIO_MODULE, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(h, nullptr) << dlerror();
    EXPECT_EQ(fs::path(PTMKIT_OIIO_MODULE).filename(), "ptm.imageio.so");
    const auto* version = static_cast<const int*>(dlsym(h, "ptm_imageio_version"));
    ASSERT_NE(version, nullptr);
    EXPECT_EQ(*version, OIIO_PLUGIN_VERSION);
    auto libVersion = reinterpret_cast<const char* (*)()>(dlsym(h, "ptm_imageio_library_version"));
    ASSERT_NE(libVersion, nullptr);
    EXPECT_EQ(std::string(libVersion()).rfind("ptmkit ", 0), 0u) << libVersion();
    for (const char* sym : {"ptm_input_extensions", "ptm_output_extensions"}) {
        const auto* exts = static_cast<const char* const*>(dlsym(h, sym));
        ASSERT_NE(exts, nullptr) << sym;
        std::set<std::string> names;
        for (const char* const* e = exts; *e; ++e) names.insert(*e);
        EXPECT_TRUE(names.count("ptm")) << sym;
        EXPECT_TRUE(names.count("rti")) << sym;
    }
    auto makeIn = reinterpret_cast<OIIO::ImageInput* (*)()>(dlsym(h, "ptm_input_imageio_create"));
    auto makeOut = reinterpret_cast<OIIO::ImageOutput* (*)()>(dlsym(h, "ptm_output_imageio_create"));
    ASSERT_NE(makeIn, nullptr);
    ASSERT_NE(makeOut, nullptr);
    std::unique_ptr<OIIO::ImageInput> in(makeIn());
    std::unique_ptr<OIIO::ImageOutput> out(makeOut());
    EXPECT_STREQ(in->format_name(), "ptm");
    EXPECT_STREQ(out->format_name(), "ptm");
    in.reset();
    out.reset();
    dlclose(h);
}

TEST(Module, ExportsNothingElse) {
    // Hidden visibility + --exclude-libs: the statically linked core stays private to the module.
    std::unique_ptr<FILE, int (*)(FILE*)> nm(popen("nm -D --defined-only " PTMKIT_OIIO_MODULE " 2>/dev/null", "r"),
                                             pclose);
    ASSERT_TRUE(nm);
    std::set<std::string> exported;
    char line[512];
    while (fgets(line, sizeof line, nm.get())) {
        std::string s(line);
        s = s.substr(s.find_last_of(' ') + 1);
        s.erase(s.find_last_not_of("\n") + 1);
        exported.insert(s);
    }
    if (exported.empty()) GTEST_SKIP() << "nm (binutils) not available";
    EXPECT_EQ(exported,
              (std::set<std::string>{"ptm_imageio_version", "ptm_imageio_library_version", "ptm_input_imageio_create",
                                     "ptm_input_extensions", "ptm_output_imageio_create", "ptm_output_extensions"}));
}

// --- options -----------------------------------------------------------------------------------

TEST(Options, ParsesEveryOption) {
    ReadParams o;
    applyQuery(o, "light=0.6,0.8&mode=diffuse-gain&gain=3.5&output=relit&type=float");
    EXPECT_FLOAT_EQ(o.light.x, 0.6f);
    EXPECT_FLOAT_EQ(o.light.y, 0.8f);
    EXPECT_NEAR(o.light.z, 0.0f, 1e-3f);  // x,y on the unit circle: z = 0
    EXPECT_EQ(o.params.mode, ptm::RelightMode::DiffuseGain);
    EXPECT_FLOAT_EQ(o.params.gain, 3.5f);
    EXPECT_TRUE(o.floatOutput);
    EXPECT_FALSE(o.coefficients);
    applyOption(o, "ptm:light", "1, 2, 3");
    EXPECT_FLOAT_EQ(o.light.z, 3.0f);
    applyOption(o, "ptm:mode", "specular");
    applyOption(o, "kd", "0.25");
    applyOption(o, "ks", "+1");
    applyOption(o, "exponent", "10");
    EXPECT_EQ(o.params.mode, ptm::RelightMode::Specular);
    EXPECT_FLOAT_EQ(o.params.kd, 0.25f);
    EXPECT_FLOAT_EQ(o.params.ks, 1.0f);
    EXPECT_FLOAT_EQ(o.params.exponent, 10.0f);
    applyOption(o, "output", "coefficients");
    EXPECT_TRUE(o.coefficients);
}

TEST(Options, RejectsBadValuesNamingTheOption) {
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"light", "0.9,0.9"},  {"light", "0,0,0"}, {"light", "1"},    {"light", "1,2,3,4"}, {"light", "nan,0,1"},
        {"light", "0.5,x"},    {"mode", "glossy"}, {"gain", ""},      {"gain", "1 2"},      {"exponent", "-1"},
        {"output", "normals"}, {"type", "half"},   {"colour", "red"},
    };
    for (const auto& [key, value] : bad) {
        ReadParams o;
        try {
            applyOption(o, key, value);
            ADD_FAILURE() << key << "=" << value << " was accepted";
        } catch (const ptm::Error& e) {
            EXPECT_EQ(e.field(), "ptm:" + key) << e.what();
        }
    }
    ReadParams o;
    EXPECT_THROW(applyQuery(o, "light"), ptm::Error);  // no '='
    EXPECT_NO_THROW(applyQuery(o, "&&light=0,0,1&"));  // empty items are harmless
}

TEST(Options, ConfigAcceptsStringsAndNumbers) {
    OIIO::ImageSpec c;
    const float light[3] = {0.1f, 0.2f, 0.9f};
    c.attribute("ptm:light", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), light);
    c.attribute("ptm:gain", 4.0f);
    c.attribute("ptm:mode", "diffuse-gain");
    c.attribute("oiio:UnassociatedAlpha", 1);  // not ours: ignored
    ReadParams o;
    applyConfig(o, c);
    EXPECT_FLOAT_EQ(o.light.y, 0.2f);
    EXPECT_FLOAT_EQ(o.params.gain, 4.0f);
    EXPECT_EQ(o.params.mode, ptm::RelightMode::DiffuseGain);
}

TEST(Options, SplitsTheQueryOnlyWhenTheNameIsNotAFile) {
    const ::ptm::test::TempDir dir("split");
    const std::string odd = (dir / "odd?name.ptm").string();
    test::writeBytes(odd, {'x'});
    EXPECT_EQ(splitQueryName(odd).path, odd);  // a real file named with '?'
    EXPECT_EQ(splitQueryName(odd).query, "");
    const SplitName s = splitQueryName((dir / "a.ptm?light=1,0,1").string());
    EXPECT_EQ(s.path, (dir / "a.ptm").string());
    EXPECT_EQ(s.query, "light=1,0,1");
    fs::remove_all(dir);
}

// --- reading -----------------------------------------------------------------------------------

TEST_F(Plugin, DefaultReadIsTheCoreRelightingAtZenith) {
    OIIO::ImageSpec spec;
    const auto pixels = readAll<std::uint8_t>(path("lrgb.ptm"), {}, &spec);
    EXPECT_EQ(spec.width, 24);
    EXPECT_EQ(spec.height, 16);
    EXPECT_EQ(spec.nchannels, 3);
    EXPECT_EQ(spec.format, OIIO::TypeUInt8);
    EXPECT_EQ(spec.get_string_attribute("ptm:format"), "PTM_FORMAT_LRGB");
    EXPECT_EQ(spec.get_string_attribute("ptm:version"), "PTM_1.2");
    EXPECT_EQ(spec.get_string_attribute("ptm:mode"), "default");
    EXPECT_EQ(spec.get_string_attribute("oiio:ColorSpace"), "sRGB");
    const ptm::Ptm p = ptm::readPtm(path("lrgb.ptm"));
    EXPECT_EQ(pixels, ptm::relight8(p, {0, 0, 1}).pixels);
    const OIIO::ParamValue* scale = spec.find_attribute("ptm:scale");
    ASSERT_NE(scale, nullptr);
    EXPECT_EQ(scale->type(), OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 6));
    EXPECT_FLOAT_EQ(scale->get_float_indexed(3), p.file.scale[3]);
}

TEST_F(Plugin, ConfigHintsAndQueryGiveTheCoreResult) {
    const ptm::Ptm p = ptm::readPtm(path("rgb.ptm"));
    ptm::RelightParams specular;
    specular.mode = ptm::RelightMode::Specular;
    specular.exponent = 20;
    const auto want = ptm::relight8(p, {-0.4f, 0.2f, 0.9f}, specular).pixels;
    EXPECT_EQ(
        readAll<std::uint8_t>(
            path("rgb.ptm"), config({{"ptm:light", "-0.4,0.2,0.9"}, {"ptm:mode", "specular"}, {"ptm:exponent", "20"}})),
        want);
    EXPECT_EQ(readAll<std::uint8_t>(path("rgb.ptm") + "?light=-0.4,0.2,0.9&mode=specular&exponent=20"), want);
    // The query overrides a hint.
    EXPECT_EQ(readAll<std::uint8_t>(path("rgb.ptm") + "?light=-0.4,0.2,0.9&exponent=20",
                                    config({{"ptm:light", "1,0,0"}, {"ptm:mode", "specular"}})),
              want);
    auto in = OIIO::ImageInput::create("ptm");
    ASSERT_TRUE(in);
    EXPECT_TRUE(in->valid_file(path("rgb.ptm") + "?light=1,0,1"));
    EXPECT_TRUE(in->valid_file(path("hsh.rti")));
    EXPECT_FALSE(in->valid_file(path("text.ptm")));
    EXPECT_FALSE(in->valid_file(path("missing.ptm")));
}

TEST_F(Plugin, FloatOutputIsTheCoreFloatRelighting) {
    const ptm::Ptm p = ptm::readPtm(path("jpeg.ptm"));
    ptm::RelightParams gain;
    gain.mode = ptm::RelightMode::DiffuseGain;
    gain.gain = 3;
    OIIO::ImageSpec spec;
    const auto pixels =
        readAll<float>(path("jpeg.ptm") + "?type=float&light=0.3,0.3&mode=diffuse-gain&gain=3", {}, &spec);
    EXPECT_EQ(spec.format, OIIO::TypeFloat);
    EXPECT_EQ(pixels, ptm::relightFloat(p, {0.3f, 0.3f, std::sqrt(1.0f - 0.18f)}, gain));
}

TEST_F(Plugin, CoefficientOutputHoldsTheCorePlanes) {
    for (const char* name : {"lrgb.ptm", "rgb.ptm"}) {
        const ptm::Ptm p = ptm::readPtm(path(name));
        OIIO::ImageSpec spec;
        const auto pixels = readAll<float>(path(name), config({{"ptm:output", "coefficients"}}), &spec);
        EXPECT_EQ(spec.nchannels, p.planes());
        EXPECT_EQ(spec.format, OIIO::TypeFloat);
        EXPECT_EQ(spec.channelnames, ptm::coeffChannelNames(p.kind()));
        EXPECT_EQ(spec.find_attribute("oiio:ColorSpace"), nullptr);  // coefficients are not colours
        for (int y = 0; y < p.height(); ++y)
            for (int x = 0; x < p.width(); ++x)
                for (int k = 0; k < p.planes(); ++k)
                    ASSERT_EQ(pixels[(std::size_t(y) * p.width() + x) * p.planes() + k], p.at(k, x, y))
                        << name << " " << x << "," << y << " plane " << k;
    }
}

TEST_F(Plugin, ReadsHshRti) {
    const ptm::Rti r = ptm::readRti(path("hsh.rti"));
    OIIO::ImageSpec spec;
    EXPECT_EQ(readAll<std::uint8_t>(path("hsh.rti") + "?light=0.4,0.2,0.8", {}, &spec),
              ptm::relight8(r, {0.4f, 0.2f, 0.8f}).pixels);
    EXPECT_EQ(spec.get_string_attribute("ptm:format"), "RTI_HSH");
    EXPECT_EQ(spec.get_int_attribute("rti:terms"), 9);
    const auto coeffs = readAll<float>(path("hsh.rti") + "?output=coefficients", {}, &spec);
    ASSERT_EQ(spec.nchannels, 27);
    EXPECT_EQ(spec.channelnames[9], "G.h0");
    EXPECT_EQ(coeffs[(3 * 16 + 5) * 27 + 9 + 2], r.at(1, 2, 5, 3));
    // The enhancement modes pass through to the core's HSH relighting, parameters included.
    ptm::RelightParams spec3;
    spec3.mode = ptm::RelightMode::Specular;
    spec3.exponent = 20;
    EXPECT_EQ(readAll<std::uint8_t>(path("hsh.rti") + "?light=0.4,0.2,0.8&mode=specular&exponent=20", {}, &spec),
              ptm::relight8(r, {0.4f, 0.2f, 0.8f}, spec3).pixels);
    EXPECT_EQ(spec.get_string_attribute("ptm:mode"), "specular");
    ptm::RelightParams normals;
    normals.mode = ptm::RelightMode::Normals;
    EXPECT_EQ(readAll<float>(path("hsh.rti") + "?mode=normals&type=float", {}, &spec),
              ptm::relightFloat(r, {0, 0, 1}, normals));
}

// --- reading from an IOProxy --------------------------------------------------------------------

std::vector<std::uint8_t> fileBytes(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(Plugin, ReadsFromMemoryExactlyWhatItReadsFromTheFile) {
    const OIIO::ImageSpec lit = config({{"ptm:light", "0.4,-0.3"}});
    const OIIO::ImageSpec coefficients = config({{"ptm:output", "coefficients"}});
    for (const char* name : {"lrgb.ptm", "rgb.ptm", "jpeg.ptm", "v11.ptm", "hsh.rti"}) {
        SCOPED_TRACE(name);
        const std::vector<std::uint8_t> bytes = fileBytes(path(name));
        ASSERT_FALSE(bytes.empty());
        OIIO::Filesystem::IOMemReader memory(bytes.data(), bytes.size());
        OIIO::ImageSpec fromFile, fromMemory;
        // The name only picks the plugin (by extension) and labels messages: no such file exists.
        const std::string label = std::string("in-memory-") + name;
        ASSERT_FALSE(fs::exists(label));
        EXPECT_EQ(readAll<std::uint8_t>(label, lit, &fromMemory, &memory),
                  readAll<std::uint8_t>(path(name), lit, &fromFile));
        EXPECT_EQ(fromMemory.width, fromFile.width);
        EXPECT_EQ(fromMemory.get_string_attribute("ptm:format"), fromFile.get_string_attribute("ptm:format"));
        EXPECT_EQ(readAll<float>(label, coefficients, nullptr, &memory), readAll<float>(path(name), coefficients));
    }
}

TEST_F(Plugin, TakesTheProxyAsTheOpenArgument) {
    const std::vector<std::uint8_t> bytes = fileBytes(path("jpeg.ptm"));
    OIIO::Filesystem::IOMemReader memory(bytes.data(), bytes.size());
    auto in = OIIO::ImageInput::open("from-argument.ptm", nullptr, &memory);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec spec = in->spec();
    std::vector<std::uint8_t> pixels(spec.image_pixels() * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeUInt8, pixels.data())) << in->geterror();
    EXPECT_EQ(pixels, ptm::relight8(ptm::readPtm(path("jpeg.ptm")), {0, 0, 1}).pixels);
    // Options in the name's query still apply: the name is not a file.
    EXPECT_EQ(readAll<float>("from-argument.ptm?type=float&light=0.2,0.5", {}, nullptr, &memory),
              ptm::relightFloat(ptm::readPtm(path("jpeg.ptm")), {0.2f, 0.5f, std::sqrt(1.0f - 0.29f)}));
}

/// The reader's valid_file(IOProxy*): through the ImageInput where OIIO declares it (2.5 and later).
bool validProxy(OIIO::Filesystem::IOProxy* io) {
#if OIIO_VERSION >= OIIO_MAKE_VERSION(2, 5, 0)
    auto in = OIIO::ImageInput::create("x.ptm");
    EXPECT_TRUE(in);
    const bool viaInput = in && in->valid_file(io);
    EXPECT_EQ(viaInput, isPtmOrRti(io));
    return viaInput;
#else
    return isPtmOrRti(io);
#endif
}

TEST_F(Plugin, RecognisesAProxyByItsFirstBytes) {
    for (const char* name : {"lrgb.ptm", "jpeg.ptm", "hsh.rti"}) {
        const std::vector<std::uint8_t> bytes = fileBytes(path(name));
        OIIO::Filesystem::IOMemReader memory(bytes.data(), bytes.size());
        EXPECT_TRUE(validProxy(&memory)) << name;
    }
    const std::string text = "P6\n2 2\n255\n";
    OIIO::Filesystem::IOMemReader notPtm(text.data(), text.size());
    EXPECT_FALSE(validProxy(&notPtm));
    OIIO::Filesystem::IOMemReader empty(nullptr, 0);
    EXPECT_FALSE(validProxy(&empty));
    EXPECT_FALSE(validProxy(nullptr));
}

TEST_F(Plugin, DamagedBytesInMemoryFailWithAMessage) {
    for (const char* name :
         {"empty.ptm", "truncated.ptm", "badversion.ptm", "huge.ptm", "badjpeg.ptm", "truncated.rti"}) {
        const std::vector<std::uint8_t> bytes = fileBytes(path(name));
        OIIO::Filesystem::IOMemReader memory(bytes.data(), bytes.size());
        const std::string label = std::string("in-memory-") + name;
        EXPECT_FALSE(OIIO::ImageInput::open(label, nullptr, &memory)) << name;
        const std::string error = OIIO::geterror();
        EXPECT_NE(error.find(label), std::string::npos) << name << ": " << error;
        EXPECT_EQ(error.find("No such file"), std::string::npos) << name << ": read the file, not the proxy: " << error;
    }
}

TEST_F(Plugin, DamagedFilesFailWithAMessageNamingThem) {
    for (const char* name : {"empty.ptm", "truncated.ptm", "badversion.ptm", "jpegls.ptm", "huge.ptm", "badjpeg.ptm",
                             "truncated.rti", "text.ptm", "missing.ptm"}) {
        auto in = OIIO::ImageInput::open(path(name));
        EXPECT_FALSE(in) << name;
        const std::string error = OIIO::geterror();
        EXPECT_NE(error.find(name), std::string::npos) << name << ": " << error;
    }
}

TEST_F(Plugin, RejectsReadsOutsideTheImage) {
    auto in = OIIO::ImageInput::open(path("lrgb.ptm"));
    ASSERT_TRUE(in);
    std::vector<std::uint8_t> row(24 * 3);
    EXPECT_FALSE(in->read_scanline(16, 0, OIIO::TypeUInt8, row.data()));
    EXPECT_FALSE(in->read_scanlines(1, 0, 0, 1, 0, 0, 3, OIIO::TypeUInt8, row.data()));  // subimage 1
    EXPECT_FALSE(in->seek_subimage(1, 0));
    (void)in->geterror();
    EXPECT_TRUE(in->read_scanline(15, 0, OIIO::TypeUInt8, row.data())) << in->geterror();
}

// Native whole-row requests skip OIIO's generic path (read_image/read_scanlines overrides);
// every other request still goes through it: both must give the same pixels.
TEST_F(Plugin, NativeFastPathAgreesWithConvertedAndStridedReads) {
    const std::vector<std::uint8_t> expected = ptm::relight8(ptm::readPtm(path("lrgb.ptm")), {0, 0, 1}).pixels;
    auto in = OIIO::ImageInput::open(path("lrgb.ptm"));
    ASSERT_TRUE(in);
    const int w = 24, h = 16;
    std::vector<std::uint8_t> native(expected.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeUnknown, native.data())) << in->geterror();
    EXPECT_EQ(native, expected);
    std::vector<std::uint8_t> rows(std::size_t(w) * 3 * 5);
    ASSERT_TRUE(in->read_scanlines(0, 0, 4, 9, 0, 0, 3, OIIO::TypeUInt8, rows.data())) << in->geterror();
    EXPECT_TRUE(std::equal(rows.begin(), rows.end(), expected.begin() + std::ptrdiff_t(w) * 3 * 4));
    // Padded rows (ystride) and a channel subset: OIIO's generic path.
    const OIIO::stride_t padded = w * 3 + 5;
    std::vector<std::uint8_t> strided(std::size_t(padded) * h, 0);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeUInt8, strided.data(), 3, padded)) << in->geterror();
    std::vector<std::uint8_t> greenBlue(std::size_t(w) * h * 2);
    ASSERT_TRUE(in->read_image(0, 0, 1, 3, OIIO::TypeUInt8, greenBlue.data())) << in->geterror();
    std::vector<float> asFloat(expected.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeFloat, asFloat.data())) << in->geterror();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                const std::uint8_t v = expected[(std::size_t(y) * w + x) * 3 + c];
                ASSERT_EQ(strided[std::size_t(y) * padded + x * 3 + c], v) << x << "," << y;
                if (c > 0) {
                    ASSERT_EQ(greenBlue[(std::size_t(y) * w + x) * 2 + c - 1], v) << x << "," << y;
                }
                ASSERT_FLOAT_EQ(asFloat[(std::size_t(y) * w + x) * 3 + c], v / 255.0f) << x << "," << y;
            }
}

TEST_F(Plugin, ConcurrentReadsOfOneInputAgree) {
    // read_native_scanlines runs concurrently on one ImageInput (what the ImageCache does).
    const std::string name = path("jpeg.ptm") + "?light=0.2,0.5&mode=specular";
    const auto want = readAll<std::uint8_t>(name);
    auto in = OIIO::ImageInput::open(name);
    ASSERT_TRUE(in);
    const int w = in->spec().width, h = in->spec().height;
    std::atomic<int> mismatches{0}, failures{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
        threads.emplace_back([&, t] {
            std::vector<std::uint8_t> rows(std::size_t(w) * 3 * 4);
            for (int iter = 0; iter < 200; ++iter) {
                const int y0 = (t * 7 + iter * 3) % (h - 3);
                if (!in->read_scanlines(0, 0, y0, y0 + 4, 0, 0, 3, OIIO::TypeUInt8, rows.data())) ++failures;
                if (!std::equal(rows.begin(), rows.end(), want.begin() + std::ptrdiff_t(y0) * w * 3)) ++mismatches;
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(failures.load(), 0);
    EXPECT_EQ(mismatches.load(), 0);
}

TEST_F(Plugin, ImageCacheServesManyThreads) {
    // The shared cache, small tiles (autotile) and a tiny memory budget, so tiles are read again
    // and again from many threads through the same plugin instance.
    OIIO::ImageCache* cache = OIIO::ImageCache::create(/*shared=*/false);
    cache->attribute("autotile", 8);
    cache->attribute("max_memory_MB", 0.01f);
    const std::string names[] = {path("lrgb.ptm") + "?light=0.5,0.3", path("rgb.ptm"), path("hsh.rti")};
    std::vector<std::vector<std::uint8_t>> want;
    for (const auto& n : names) want.push_back(readAll<std::uint8_t>(n));
    std::atomic<int> mismatches{0}, failures{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
        threads.emplace_back([&, t] {
            for (int iter = 0; iter < 60; ++iter) {
                const std::size_t f = std::size_t(t + iter) % 3;
                const OIIO::ustring file(names[f]);
                const OIIO::ImageSpec* spec = cache->imagespec(file);
                if (!spec) {
                    ++failures;
                    continue;
                }
                std::vector<std::uint8_t> px(spec->image_pixels() * 3);
                if (!cache->get_pixels(file, 0, 0, 0, spec->width, 0, spec->height, 0, 1, OIIO::TypeUInt8, px.data()))
                    ++failures;
                else if (px != want[f])
                    ++mismatches;
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(failures.load(), 0) << cache->geterror();
    EXPECT_EQ(mismatches.load(), 0);
    OIIO::ImageCache::destroy(cache);
}

TEST_F(Plugin, ReadsTheRealTablet) {
    PTMKIT_REQUIRE_DATA(tablet, "ptm/tablet1.ptm");
    OIIO::ImageSpec spec;
    const auto pixels = readAll<std::uint8_t>(tablet, config({{"ptm:light", "0.5,0.3"}}), &spec);
    EXPECT_EQ(spec.get_string_attribute("ptm:format"), "PTM_FORMAT_JPEG_LRGB");
    EXPECT_EQ(spec.get_int_attribute("ptm:jpegquality"), 95);
    EXPECT_EQ(pixels, ptm::relight8(ptm::readPtm(tablet), {0.5f, 0.3f, std::sqrt(1.0f - 0.34f)}).pixels);
}

// --- writing -----------------------------------------------------------------------------------

TEST(Writer, AdvertisesWhatOiiotoolNeeds) {
    registerPtmFormat();
    auto out = OIIO::ImageOutput::create("x.ptm");
    ASSERT_TRUE(out);
    EXPECT_TRUE(out->supports("nchannels"));  // else oiiotool keeps only R,G,B of a coefficient image
    EXPECT_TRUE(out->supports("alpha"));
    EXPECT_TRUE(out->supports("random_access"));
    EXPECT_FALSE(out->supports("tiles"));
    EXPECT_FALSE(out->supports("multiimage"));
}

/// Writes `p` as a coefficient image through the plugin (channels shuffled when `shuffle`).
bool writeThroughPlugin(const std::string& file, const ptm::Ptm& p, const std::string& compression = "",
                        bool shuffle = false, std::string* error = nullptr) {
    registerPtmFormat();
    auto out = OIIO::ImageOutput::create(file);
    if (!out) return false;
    const int n = p.planes();
    OIIO::ImageSpec spec(p.width(), p.height(), n, OIIO::TypeFloat);
    std::vector<std::string> names = ptm::coeffChannelNames(p.kind());
    std::vector<int> channelOfPlane(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) channelOfPlane[std::size_t(k)] = shuffle ? n - 1 - k : k;
    for (int k = 0; k < n; ++k) spec.channelnames[std::size_t(channelOfPlane[std::size_t(k)])] = names[std::size_t(k)];
    if (!compression.empty()) spec.attribute("compression", compression);
    std::vector<float> pixels(p.pixelCount() * std::size_t(n));
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x)
            for (int k = 0; k < n; ++k)
                pixels[(std::size_t(y) * p.width() + x) * n + channelOfPlane[std::size_t(k)]] = p.at(k, x, y);
    const bool ok = out->open(file, spec) && out->write_image(OIIO::TypeFloat, pixels.data()) && out->close();
    if (error) *error = out->geterror();
    return ok;
}

/// Largest coefficient difference between two PTMs of the same shape.
float maxDifference(const ptm::Ptm& a, const ptm::Ptm& b) {
    EXPECT_EQ(a.data().size(), b.data().size());
    float m = 0;
    for (std::size_t i = 0; i < a.data().size() && i < b.data().size(); ++i)
        m = std::max(m, std::abs(a.data()[i] - b.data()[i]));
    return m;
}

TEST(Writer, WritesLrgbRgbAndJpegThatTheCoreReadsBack) {
    const ::ptm::test::TempDir dir("writer");
    const ptm::Ptm lrgb = test::syntheticLrgb(16, 8), rgb = test::syntheticRgb(10, 6);
    ASSERT_TRUE(writeThroughPlugin((dir / "l.ptm").string(), lrgb));
    ASSERT_TRUE(writeThroughPlugin((dir / "r.ptm").string(), rgb, "", /*shuffle=*/true));
    ASSERT_TRUE(writeThroughPlugin((dir / "j.ptm").string(), lrgb, "jpeg:80"));
    const ptm::Ptm l = ptm::readPtm((dir / "l.ptm").string()), r = ptm::readPtm((dir / "r.ptm").string()),
                   j = ptm::readPtm((dir / "j.ptm").string());
    EXPECT_EQ(l.file.format, ptm::FileFormat::Lrgb);
    EXPECT_EQ(r.file.format, ptm::FileFormat::Rgb);
    EXPECT_EQ(j.file.format, ptm::FileFormat::JpegLrgb);
    EXPECT_EQ(j.file.jpegQuality, 80);
    // 8-bit quantisation: a coefficient step is scale/255 in file units; these ranges are < 2.
    EXPECT_LT(maxDifference(l, lrgb), 0.01f);
    EXPECT_LT(maxDifference(r, rgb), 0.01f);  // also proves the shuffled channels were matched by name
    EXPECT_LT(maxDifference(j, lrgb), 0.1f);
    // And exactly what the core writes from the same data.
    EXPECT_EQ(ptm::readFileBytes((dir / "l.ptm").string()), ptm::encodePtm(lrgb));
    fs::remove_all(dir);
}

TEST(Writer, RejectsWhatIsNotACoefficientImageAndLeavesNoFile) {
    registerPtmFormat();
    const ::ptm::test::TempDir dir("writer-reject");
    const std::string file = (dir / "flat.ptm").string();
    auto out = OIIO::ImageOutput::create(file);
    ASSERT_TRUE(out);
    EXPECT_FALSE(out->open(file, OIIO::ImageSpec(8, 8, 3, OIIO::TypeUInt8)));
    EXPECT_NE(out->geterror().find("coefficient image"), std::string::npos);
    OIIO::ImageSpec tenChannels(8, 8, 10, OIIO::TypeFloat);
    EXPECT_FALSE(out->open(file, tenChannels));
    EXPECT_NE(out->geterror().find("9 channels"), std::string::npos);
    OIIO::ImageSpec nine(8, 8, 9, OIIO::TypeFloat);
    EXPECT_FALSE(out->open(file, nine, OIIO::ImageOutput::AppendSubimage));
    (void)out->geterror();
    // RGB PTMs cannot be JPEG-compressed.
    std::string error;
    EXPECT_FALSE(writeThroughPlugin(file, test::syntheticRgb(8, 4), "jpeg", false, &error));
    EXPECT_NE(error.find("LRGB"), std::string::npos) << error;
    // Scanlines missing at close(): an error, and no partial file.
    ASSERT_TRUE(out->open(file, nine)) << out->geterror();
    std::vector<float> row(8 * 9, 0.5f);
    EXPECT_TRUE(out->write_scanline(0, 0, OIIO::TypeFloat, row.data()));
    EXPECT_FALSE(out->write_scanline(8, 0, OIIO::TypeFloat, row.data()));
    EXPECT_FALSE(out->close());
    EXPECT_NE(out->geterror().find("7 of 8 scanlines"), std::string::npos);
    EXPECT_FALSE(fs::exists(file));
    fs::remove_all(dir);
}

/// Writes `r` as its coefficient image through the plugin, channels in reverse order (matched by
/// name) or, with `names` false, unnamed in plane order.
bool writeRtiThroughPlugin(const std::string& file, const ptm::Rti& r, bool names, std::string* error = nullptr) {
    registerPtmFormat();
    auto out = OIIO::ImageOutput::create(file);
    if (!out) return false;
    const int n = r.bands * r.terms;
    OIIO::ImageSpec spec(r.width, r.height, n, OIIO::TypeFloat);
    const std::vector<std::string> planeNames = ptm::rtiChannelNames(r.bands, r.terms);
    for (int k = 0; k < n; ++k)
        spec.channelnames[std::size_t(k)] =
            names ? planeNames[std::size_t(n - 1 - k)] : OIIO::Strutil::sprintf("c%d", k);
    std::vector<float> pixels(r.pixelCount() * std::size_t(n));
    for (std::size_t p = 0; p < r.pixelCount(); ++p)
        for (int k = 0; k < n; ++k)
            pixels[p * n + std::size_t(names ? n - 1 - k : k)] = r.coeffs[std::size_t(k) * r.pixelCount() + p];
    const bool ok = out->open(file, spec) && out->write_image(OIIO::TypeFloat, pixels.data()) && out->close();
    if (error) *error = out->geterror();
    return ok;
}

TEST(Writer, WritesHshRtiThatTheCoreReadsBack) {
    const ::ptm::test::TempDir dir("writer-rti");
    const ptm::Rti r = ptm::decodeRti(test::syntheticRti(16, 10));
    for (const bool names : {true, false}) {
        const std::string file = (dir / (names ? "named.rti" : "plain.rti")).string();
        ASSERT_TRUE(writeRtiThroughPlugin(file, r, names));
        // Exactly what the core writes from the same coefficients (each term's min/max range).
        ptm::Rti free = r;
        free.scale.clear(), free.bias.clear();
        EXPECT_EQ(ptm::readFileBytes(file), ptm::encodeRti(free)) << file;
        const ptm::Rti back = ptm::readRti(file);
        ASSERT_EQ(back.coeffs.size(), r.coeffs.size());
        for (int t = 0; t < r.terms; ++t)
            for (int b = 0; b < r.bands; ++b)
                for (std::size_t p = 0; p < r.pixelCount(); ++p)  // half a step of the written grid
                    ASSERT_LE(std::abs(back.plane(b, t)[p] - r.plane(b, t)[p]), 0.5f * back.scale[t] / 255 + 1e-6f);
    }
    fs::remove_all(dir);
}

TEST(Writer, RejectsWhatIsNotAnHshCoefficientImageAndLeavesNoFile) {
    registerPtmFormat();
    const ::ptm::test::TempDir dir("writer-rti-reject");
    const std::string file = (dir / "bad.rti").string();
    std::string error;
    // A PTM's coefficients are not an HSH image.
    EXPECT_FALSE(writeThroughPlugin(file, test::syntheticRgb(8, 4), "", false, &error));
    EXPECT_NE(error.find("27 channels"), std::string::npos) << error;
    // A partial match of the names.
    auto out = OIIO::ImageOutput::create(file);
    OIIO::ImageSpec spec(8, 4, 27, OIIO::TypeFloat);
    spec.channelnames = ptm::rtiChannelNames(3, 9);
    spec.channelnames[13] = "other";
    EXPECT_FALSE(out->open(file, spec));
    EXPECT_NE(out->geterror().find("'G.h4' is missing"), std::string::npos);
    // Non-finite coefficients: the core's writer refuses them at close().
    ptm::Rti r = ptm::decodeRti(test::syntheticRti(8, 4));
    r.coeffs[5] = std::nanf("");
    EXPECT_FALSE(writeRtiThroughPlugin(file, r, true, &error));
    EXPECT_FALSE(error.empty());
    EXPECT_FALSE(fs::exists(file));
    fs::remove_all(dir);
}

TEST(Writer, AcceptsScanlinesInAnyOrderAndAnyType) {
    registerPtmFormat();
    const ::ptm::test::TempDir dir("writer-order");
    const std::string file = (dir / "o.ptm").string();
    const ptm::Ptm p = test::syntheticLrgb(8, 4);
    auto out = OIIO::ImageOutput::create(file);
    OIIO::ImageSpec spec(8, 4, 9, OIIO::TypeHalf);  // converted to float by the writer
    spec.channelnames = ptm::coeffChannelNames(ptm::PtmFormat::Lrgb);
    ASSERT_TRUE(out->open(file, spec));
    std::vector<float> row(8 * 9);
    for (int y : {3, 1, 0, 2}) {
        ptm::interleaveRows(p, y, y + 1, row.data(), 8 * 9);
        ASSERT_TRUE(out->write_scanline(y, 0, OIIO::TypeFloat, row.data()));
    }
    ASSERT_TRUE(out->close()) << out->geterror();
    EXPECT_LT(maxDifference(ptm::readPtm(file), p), 0.01f);
    fs::remove_all(dir);
}

}  // namespace
