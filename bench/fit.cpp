// SPDX-License-Identifier: Apache-2.0
// Fitting speed and memory.
//   bench_fit                       Google Benchmark: fast fit vs the per-pixel reference loop,
//                                   LRGB/RGB, trimmed, on 50 synthetic 8-bit photos of 1 MP.
//   bench_fit --peak48mp [hsh2|hsh3]
//                                   streams 50 generated photos of 8000×6000 through the
//                                   band-by-band fitter (LRGB, or HSH of order 2/3 written to a
//                                   file) and prints the peak RSS.
//   bench_fit --make-jpegs DIR [--smooth]
//                                   writes 50 JPEG photos of 2048×2048 under 50 lights and
//                                   lights.lp, for timing `ptmkit fit`: camera-like photos (a
//                                   rough, mottled relief with sensor noise, ~1 MB each) or, with
//                                   --smooth, the smooth relief (~0.26 MB each, decodes ~3x faster).
//   bench_fit --decode DIR          time to only decode DIR's JPEGs on 2 threads (the baseline).
#include <benchmark/benchmark.h>
#include <jpeglib.h>
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fit/fit_detail.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm/fit.hpp"
#include "ptm/lights.hpp"
#include "ptm/simd.hpp"

namespace {

std::vector<ptm::Vec3> lights50() {
    std::vector<ptm::Vec3> out;
    for (int i = 0; i < 50; ++i) {
        const double elev = (25.0 + 60.0 * (i + 0.5) / 50) * M_PI / 180.0, az = i * 2.399963229728653;
        out.push_back(
            {float(std::cos(elev) * std::cos(az)), float(std::cos(elev) * std::sin(az)), float(std::sin(elev))});
    }
    return out;
}

// Rows [y0, y0+rows) of a w-wide RGB photo of a Lambertian relief under light l.
void renderRows(std::uint8_t* dst, int w, int y0, int rows, const ptm::Vec3& l) {
    for (int y = y0; y < y0 + rows; ++y)
        for (int x = 0; x < w; ++x) {
            const float nx = 0.6f * std::sin(x * 0.02f) * std::cos(y * 0.013f),
                        ny = 0.5f * std::cos(x * 0.011f + y * 0.017f);
            const float shade = std::max(0.0f, (nx * l.x + ny * l.y + l.z) / std::sqrt(nx * nx + ny * ny + 1));
            auto* p = dst + (std::size_t(y - y0) * w + x) * 3;
            p[0] = std::uint8_t(230 * shade), p[1] = std::uint8_t(180 * shade), p[2] = std::uint8_t(120 * shade);
        }
}

struct Photos {
    int w, h;
    std::vector<ptm::Vec3> lights = lights50();
    std::vector<std::vector<std::uint8_t>> data;
    std::vector<ptm::ImageView> views;
    Photos(int w_, int h_) : w(w_), h(h_) {
        for (const auto& l : lights) {
            data.emplace_back(std::size_t(w) * h * 3);
            renderRows(data.back().data(), w, 0, h, l);
            views.push_back(ptm::ImageView::packed(data.back().data(), w, h, 3, ptm::SampleType::U8));
        }
    }
};

const Photos& megapixel() {
    static const Photos p(1024, 1024);
    return p;
}

// Process CPU time (user + sys, all threads): wall time is meaningless on a loaded machine.
double processCpu() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// Runs the timed loop; reports pixel-samples (one photo pixel) per wall second (items) and per
// process CPU second, and the process CPU milliseconds per fit.
template <typename Body>
void timed(benchmark::State& s, Body&& body) {
    const double c0 = processCpu();
    for (auto _ : s) body();
    const double cpu = processCpu() - c0;
    const double samples = double(s.iterations()) * 50 * 1024 * 1024;
    s.SetItemsProcessed(std::int64_t(samples));
    s.counters["samples/cpu_s"] = samples / std::max(cpu, 1e-9);
    s.counters["cpu_ms/fit"] = 1e3 * cpu / double(s.iterations());
}

void BM_FitFast(benchmark::State& s) {
    const auto& p = megapixel();
    ptm::FitParams o;
    o.kind = s.range(0) ? ptm::PtmFormat::Rgb : ptm::PtmFormat::Lrgb;
    o.exec.threads = 2;
    timed(s, [&] { benchmark::DoNotOptimize(ptm::fitPtm(p.views, p.lights, o)); });
}

void BM_FitTrimmed(benchmark::State& s) {
    const auto& p = megapixel();
    ptm::FitParams o;
    o.kind = ptm::PtmFormat::Lrgb;
    o.trimDark = o.trimBright = int(s.range(0));
    o.exec.threads = 2;
    timed(s, [&] { benchmark::DoNotOptimize(ptm::fitPtm(p.views, p.lights, o)); });
}

// Reference: the plain per-pixel loop (one thread, double sums of pinv·samples, same LRGB solve).
void BM_FitReference(benchmark::State& s) {
    const auto& p = megapixel();
    const auto d = ptm::detail::makeDesign(ptm::checkLights(p.lights));
    float meanRow[6];
    for (int k = 0; k < 6; ++k) meanRow[k] = float(d.meanRow[k]);
    timed(s, [&] {
        ptm::Ptm out(p.w, p.h, s.range(0) ? ptm::PtmFormat::Rgb : ptm::PtmFormat::Lrgb);
        for (std::size_t q = 0; q < out.pixelCount(); ++q) {
            float f[3][6];
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 6; ++k) {
                    double sum = 0;
                    for (int i = 0; i < 50; ++i)
                        sum += d.pinv[std::size_t(k) * 50 + i] * p.data[std::size_t(i)][q * 3 + c] / 255.0;
                    f[c][k] = float(sum);
                }
            if (s.range(0)) {
                for (int c = 0; c < 3; ++c)
                    for (int k = 0; k < 6; ++k) out.plane(6 * c + k)[q] = f[c][k];
            } else {
                float l[9];
                ptm::detail::lrgbPixel(d.cholesky.data(), meanRow, f, l);
                for (int k = 0; k < 9; ++k) out.plane(k)[q] = l[k];
            }
        }
        benchmark::DoNotOptimize(out);
    });
}

BENCHMARK(BM_FitFast)->Arg(0)->Arg(1)->ArgName("rgb")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FitReference)->Arg(0)->Arg(1)->ArgName("rgb")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FitTrimmed)->Arg(2)->ArgName("trim")->Unit(benchmark::kMillisecond)->UseRealTime();

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

constexpr int k48Width = 8000, k48Height = 6000;

// 50 photos of 8000×6000 under lights50(), generated on the fly 16 rows at a time into
// fitter.addAll (no photo is ever whole in memory).
template <typename Fitter>
void stream48mp(Fitter& fitter, const std::vector<ptm::Vec3>& lights) {
    const int w = k48Width, h = k48Height, rows = 16;
    std::vector<std::vector<std::uint8_t>> band(50, std::vector<std::uint8_t>(std::size_t(w) * rows * 3));
    for (int y = 0; y < h; y += rows) {
        const int r = std::min(rows, h - y);
        std::vector<ptm::ImageView> views;
        for (int i = 0; i < 50; ++i) {
            renderRows(band[std::size_t(i)].data(), w, y, r, lights[std::size_t(i)]);
            views.push_back(ptm::ImageView::packed(band[std::size_t(i)].data(), w, r, 3, ptm::SampleType::U8));
        }
        fitter.addAll(views, y);
    }
}

double peakRssMb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
}

// As peak48mp, through the HSH fitter of order 2 or 3, the .rti streamed to a file as
// `ptmkit fit --format hsh` writes it (removed afterwards).
int peak48mpHsh(int order) {
    const auto lights = lights50();
    ptm::HshFitParams o;
    o.order = order;
    o.exec.threads = 2;
    ptm::HshFitter f(k48Width, k48Height, lights, o);
    const double t0 = now();
    stream48mp(f, lights);
    const double t1 = now();
    const std::string path = (std::filesystem::temp_directory_path() / "bench_fit_48mp.rti").string();
    const ptm::HshFitSummary s = f.finishFile(path);
    const double bytes = double(std::filesystem::file_size(path));
    std::filesystem::remove(path);
    std::printf(
        "48 MP x 50 photos, HSH order %d, band-by-band: %.1f s (incl. rendering the photos; finish %.1f s), "
        "peak RSS %.0f MB (the .rti file: %.0f MB; ridge %g)\n",
        order, now() - t0, now() - t1, peakRssMb(), bytes / 1e6, s.ridge);
    return 0;
}

int peak48mp() {
    const auto lights = lights50();
    ptm::FitParams o;
    o.exec.threads = 2;
    ptm::Fitter f(k48Width, k48Height, lights, o);
    const double t0 = now();
    stream48mp(f, lights);
    const ptm::Ptm p = f.finish();
    std::printf(
        "48 MP x 50 photos, LRGB, band-by-band: %.1f s (incl. rendering the photos), peak RSS %.0f MB "
        "(output PTM alone: %.0f MB)\n",
        now() - t0, peakRssMb(), p.data().size() * 4.0 / 1e6);
    return 0;
}

// Smooth value noise in [0, 1] with the given period in pixels (hash of the lattice corners).
float valueNoise(float x, float y, float period, std::uint32_t seed) {
    auto hash = [seed](std::int32_t i, std::int32_t j) {
        std::uint32_t v = std::uint32_t(i) * 0x8da6b343u ^ std::uint32_t(j) * 0xd8163841u ^ seed * 0xcb1ab31fu;
        v ^= v >> 13, v *= 0x5bd1e995u, v ^= v >> 15;
        return float(v & 0xFFFFFF) / float(0xFFFFFF);
    };
    const float u = x / period, v = y / period;
    const std::int32_t i = std::int32_t(std::floor(u)), j = std::int32_t(std::floor(v));
    float fu = u - float(i), fv = v - float(j);
    fu = fu * fu * (3 - 2 * fu), fv = fv * fv * (3 - 2 * fv);
    const float a = hash(i, j) + fu * (hash(i + 1, j) - hash(i, j));
    const float b = hash(i, j + 1) + fu * (hash(i + 1, j + 1) - hash(i, j + 1));
    return a + fv * (b - a);
}

// A camera-like capture: a rough relief (5 octaves, 2..64 px) with a mottled albedo, shaded
// Lambertian, plus Gaussian sensor noise of 1.5 levels. Fills `photos` (w·h·3 bytes each).
void renderCameraPhotos(int w, int h, const std::vector<ptm::Vec3>& lights,
                        std::vector<std::vector<std::uint8_t>>& photos) {
    std::vector<float> height(std::size_t(w) * h), albedo(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float z = 0, amp = 8.0f;
            for (float period = 64; period >= 2; period /= 2, amp *= 0.5f)
                z += amp * valueNoise(float(x), float(y), period, 1);
            height[std::size_t(y) * w + x] = z;
            albedo[std::size_t(y) * w + x] = 0.55f + 0.45f * valueNoise(float(x), float(y), 24, 2);
        }
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 1.5f);
    photos.assign(lights.size(), std::vector<std::uint8_t>(std::size_t(w) * h * 3));
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const ptm::Vec3 l = lights[i];
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const auto at = [&](int xx, int yy) {
                    return height[std::size_t(std::clamp(yy, 0, h - 1)) * w + std::size_t(std::clamp(xx, 0, w - 1))];
                };
                // Image y runs down, the light's y up.
                const float nx = -(at(x + 1, y) - at(x - 1, y)) * 0.5f, ny = (at(x, y + 1) - at(x, y - 1)) * 0.5f;
                const float shade = std::max(0.0f, (nx * l.x + ny * l.y + l.z) / std::sqrt(nx * nx + ny * ny + 1));
                const float a = albedo[std::size_t(y) * w + x] * shade;
                auto* p = photos[i].data() + (std::size_t(y) * w + x) * 3;
                const float rgb[3] = {235 * a, 190 * a, 140 * a};
                for (int c = 0; c < 3; ++c) p[c] = std::uint8_t(std::clamp(rgb[c] + noise(rng) + 0.5f, 0.0f, 255.0f));
            }
    }
}

int makeJpegs(const std::string& dir, bool smooth) {
    std::filesystem::create_directories(dir);
    const int w = 2048, h = 2048;
    const auto lights = lights50();
    std::vector<std::vector<std::uint8_t>> camera;
    if (!smooth) renderCameraPhotos(w, h, lights, camera);
    std::vector<std::uint8_t> img(std::size_t(w) * h * 3);
    std::vector<ptm::LightEntry> entries;
    for (int i = 0; i < 50; ++i) {
        if (smooth)
            renderRows(img.data(), w, 0, h, lights[std::size_t(i)]);
        else
            img.swap(camera[std::size_t(i)]);
        const std::string name = "photo_" + std::to_string(i) + ".jpg";
        FILE* f = std::fopen((std::filesystem::path(dir) / name).c_str(), "wb");
        if (!f) return 1;
        jpeg_compress_struct c{};
        jpeg_error_mgr e{};
        c.err = jpeg_std_error(&e);
        jpeg_create_compress(&c);
        jpeg_stdio_dest(&c, f);
        c.image_width = w, c.image_height = h, c.input_components = 3, c.in_color_space = JCS_RGB;
        jpeg_set_defaults(&c);
        jpeg_set_quality(&c, 92, TRUE);
        jpeg_start_compress(&c, TRUE);
        for (int y = 0; y < h; ++y) {
            JSAMPROW row = img.data() + std::size_t(y) * w * 3;
            jpeg_write_scanlines(&c, &row, 1);
        }
        jpeg_finish_compress(&c);
        jpeg_destroy_compress(&c);
        std::fclose(f);
        entries.push_back({name, "", lights[std::size_t(i)]});
    }
    ptm::writeLp((std::filesystem::path(dir) / "lights.lp").string(), entries);
    std::printf("wrote 50 JPEGs of %dx%d and lights.lp to %s\n", w, h, dir.c_str());
    return 0;
}

int decodeOnly(const std::string& dir) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".jpg") files.push_back(e.path().string());
    const double t0 = now();
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        std::vector<std::uint8_t> row;
        for (std::size_t i; (i = next++) < files.size();) {
            FILE* f = std::fopen(files[i].c_str(), "rb");
            jpeg_decompress_struct c{};
            jpeg_error_mgr e{};
            c.err = jpeg_std_error(&e);
            jpeg_create_decompress(&c);
            jpeg_stdio_src(&c, f);
            jpeg_read_header(&c, TRUE);
            jpeg_start_decompress(&c);
            row.resize(std::size_t(c.output_width) * c.output_components);
            while (c.output_scanline < c.output_height) {
                JSAMPROW r = row.data();
                jpeg_read_scanlines(&c, &r, 1);
            }
            jpeg_finish_decompress(&c);
            jpeg_destroy_decompress(&c);
            std::fclose(f);
        }
    };
    std::thread t(work);
    work();
    t.join();
    std::printf("decoded %zu JPEGs on 2 threads in %.3f s\n", files.size(), now() - t0);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::strncmp(argv[1], "--benchmark", 11) != 0)
        std::printf("simd: %s\n", ptm::simdSummary().c_str());
    if (argc >= 2 && std::strcmp(argv[1], "--peak48mp") == 0) {
        if (argc >= 3 && std::strcmp(argv[2], "hsh2") == 0) return peak48mpHsh(2);
        if (argc >= 3 && std::strcmp(argv[2], "hsh3") == 0) return peak48mpHsh(3);
        return peak48mp();
    }
    if (argc >= 3 && std::strcmp(argv[1], "--make-jpegs") == 0)
        return makeJpegs(argv[2], argc >= 4 && std::strcmp(argv[3], "--smooth") == 0);
    if (argc >= 3 && std::strcmp(argv[1], "--decode") == 0) return decodeOnly(argv[2]);
    // Keep freed output buffers mapped so repeated fits measure the arithmetic, not the kernel
    // zero-filling 36-72 MB of fresh pages per iteration (a one-off cost per process). Large
    // blocks must come from the heap for that (M_MMAP_THRESHOLD is capped at 32 MB, so mmap is
    // switched off instead) and the heap must not be trimmed.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("simd", ptm::simdSummary());  // the level the kernels run at
    benchmark::RunSpecifiedBenchmarks();
    return 0;
}
