// SPDX-License-Identifier: Apache-2.0
// The JPEG model of jpeg_model.hpp: a float DCT, quantisation, and JPEG's Huffman symbol counts.
#include "format/jpeg_model.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <queue>

#include <jpeglib.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "format/jpeg_errors.hpp"

namespace ptm::detail {
namespace {

// A row of 8 floats: the transforms' loops over one index as whole-row operations (SSE or AVX
// code), each lane's sum still in ascending order of the other index, as a scalar loop sums it
// (the same results). Rows pass between functions by reference only (no vector ABI).
typedef float Row __attribute__((vector_size(8 * sizeof(float))));
const Row& load(Row& r, const float* p) {
    std::memcpy(&r, p, sizeof r);
    return r;
}
void store(const Row& r, float* p) { std::memcpy(p, &r, sizeof r); }

struct Tables {
    float dct[8][8];         // dct[u][x] = C(u) / 2 · cos((2x + 1) u π / 16): JPEG's orthonormal DCT
    float transposed[8][8];  // transposed[x][u] = dct[u][x]
    int zigzag[64];          // zigzag index -> natural index (row · 8 + column)
    Tables() {
        const double pi = std::acos(-1.0);
        for (int u = 0; u < 8; ++u)
            for (int x = 0; x < 8; ++x) {
                dct[u][x] = float((u == 0 ? std::sqrt(0.5) : 1.0) / 2 * std::cos((2 * x + 1) * u * pi / 16));
                transposed[x][u] = dct[u][x];
            }
        int k = 0;
        for (int s = 0; s < 15; ++s)  // anti-diagonals, alternating direction, starting rightwards
            for (int i = 0; i <= s; ++i) {
                const int row = s % 2 ? i : s - i, column = s - row;
                if (row < 8 && column < 8) zigzag[k++] = row * 8 + column;
            }
    }
};
const Tables& tables() {
    static const Tables t;
    return t;
}

// Bits of the magnitude category JPEG codes a value in (0 for 0).
int category(int v) { return int(std::bit_width(unsigned(v < 0 ? -v : v))); }

// Optimal (Huffman) code lengths of the symbols counted, in bits; JPEG's 16-bit limit is ignored
// (it binds only for very skewed counts and then costs a fraction of a percent).
double huffmanBits(const std::uint64_t* counts, int symbols, int& used) {
    std::priority_queue<std::uint64_t, std::vector<std::uint64_t>, std::greater<>> heap;
    for (int s = 0; s < symbols; ++s)
        if (counts[s]) heap.push(counts[s]);
    used = int(heap.size());
    if (heap.size() == 1) return double(heap.top());  // one symbol: one bit each
    // Σ count · length is the sum of the merged weights.
    double bits = 0;
    while (heap.size() > 1) {
        const std::uint64_t a = heap.top();
        heap.pop();
        const std::uint64_t b = heap.top();
        heap.pop();
        bits += double(a + b);
        heap.push(a + b);
    }
    return bits;
}

// Bit k set where q[k] != 0.
std::uint64_t nonzeroMask(const int* q) {
#if defined(__SSE2__)
    // 16 values at a time: packed to 16 then 8 bits (saturating, so non-zero stays non-zero).
    std::uint64_t mask = 0;
    for (int k = 0; k < 64; k += 16) {
        __m128i v[4];
        std::memcpy(v, q + k, sizeof v);
        const __m128i bytes = _mm_packs_epi16(_mm_packs_epi32(v[0], v[1]), _mm_packs_epi32(v[2], v[3]));
        const unsigned zero = unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, _mm_setzero_si128())));
        mask |= std::uint64_t(~zero & 0xFFFFu) << k;
    }
    return mask;
#else
    std::uint64_t mask = 0;
    for (int k = 0; k < 64; ++k) mask |= std::uint64_t(q[k] != 0) << k;
    return mask;
#endif
}

}  // namespace

JpegSteps jpegSteps(int quality, int flatStep) {
    JpegSteps steps{};
    if (flatStep > 0) {
        steps.fill(std::uint16_t(std::clamp(flatStep, 1, 255)));
        return steps;
    }
    // libjpeg's own scaling of its standard table (jpeg_set_quality), read back from it.
    jpeg_compress_struct cinfo;
    JpegErrorManager err;
    std::memset(&cinfo, 0, sizeof cinfo);
    installJpegErrorManager(err, reinterpret_cast<j_common_ptr>(&cinfo));
    if (setjmp(err.jump)) {  // not reached: setting a quality cannot fail
        jpeg_destroy_compress(&cinfo);
        steps.fill(1);
        return steps;
    }
    jpeg_create_compress(&cinfo);
    cinfo.in_color_space = JCS_GRAYSCALE;
    cinfo.input_components = 1;
    jpeg_set_defaults(&cinfo);
    jpeg_set_quality(&cinfo, quality, TRUE);
    const int* zigzag = tables().zigzag;
    for (int k = 0; k < 64; ++k) steps[std::size_t(k)] = std::uint16_t(cinfo.quant_tbl_ptrs[0]->quantval[zigzag[k]]);
    jpeg_destroy_compress(&cinfo);
    return steps;
}

JpegBlocks jpegBlocks(const std::uint8_t* pixels, int width, int rows, const float* weights) {
    const Tables& t = tables();
    JpegBlocks b;
    b.width = width, b.rows = rows;
    b.blocksX = (width + 7) / 8, b.blocksY = (rows + 7) / 8;
    const std::size_t count = std::size_t(b.blocksX) * std::size_t(b.blocksY);
    b.coefficients.resize(count * 64);
    b.weights.assign(count, 1.0f);
    for (int by = 0; by < b.blocksY; ++by)
        for (int bx = 0; bx < b.blocksX; ++bx) {
            float block[8][8], rowsDone[8][8];
            double weight = 0;
            for (int y = 0; y < 8; ++y) {
                const std::size_t py = std::size_t(std::min(by * 8 + y, rows - 1));
                for (int x = 0; x < 8; ++x) {
                    const std::size_t i = py * std::size_t(width) + std::size_t(std::min(bx * 8 + x, width - 1));
                    block[y][x] = float(pixels[i]) - 128.0f;
                    if (weights) weight += double(weights[i]);
                }
            }
            Row r;
            for (int u = 0; u < 8; ++u) {  // columns: rowsDone[u][x] = Σ_y dct[u][y] · block[y][x]
                Row sum{};
                for (int y = 0; y < 8; ++y) sum += t.dct[u][y] * load(r, block[y]);
                store(sum, rowsDone[u]);
            }
            const std::size_t index = std::size_t(by) * std::size_t(b.blocksX) + std::size_t(bx);
            float* out = b.coefficients.data() + index * 64;
            float natural[64];
            for (int u = 0; u < 8; ++u) {  // rows: natural[u][v] = Σ_x rowsDone[u][x] · dct[v][x]
                Row sum{};
                for (int x = 0; x < 8; ++x) sum += rowsDone[u][x] * load(r, t.transposed[x]);
                store(sum, natural + u * 8);
            }
            for (int k = 0; k < 64; ++k) out[k] = natural[t.zigzag[k]];
            if (weights) b.weights[index] = float(weight / 64);
        }
    return b;
}

JpegEstimate estimateJpeg(const JpegBlocks& blocks, const JpegSteps& steps) {
    float inverse[64], step[64];
    for (int k = 0; k < 64; ++k) step[k] = float(steps[std::size_t(k)]), inverse[k] = 1.0f / step[k];
    std::uint64_t dc[17] = {}, ac[256] = {};
    std::uint64_t extraBits = 0;
    double error = 0;
    int previousDc = 0;
    const std::size_t count = blocks.weights.size();
    for (std::size_t b = 0; b < count; ++b) {
        const float* c = blocks.coefficients.data() + b * 64;
        int q[64];
        float squares[64];
        for (int k = 0; k < 64; ++k) {  // a loop the compiler vectorises (no sum in it)
            const float scaled = c[k] * inverse[k];
            q[k] = int(scaled + (scaled >= 0 ? 0.5f : -0.5f));
            const float e = c[k] - float(q[k]) * step[k];
            squares[k] = e * e;
        }
        float blockError = 0;
        for (int k = 0; k < 64; ++k) blockError += squares[k];       // in order: the sum does not depend on the build
        std::uint64_t nonzero = nonzeroMask(q) & ~std::uint64_t(1);  // the AC coefficients
        // The decoder rounds its pixels to integers: about 1/12 more per pixel (uniform rounding).
        error += double(blocks.weights[b]) * (double(blockError) + 64.0 / 12);
        const int size = category(q[0] - previousDc);
        ++dc[size], extraBits += unsigned(size);
        previousDc = q[0];
        int last = 0;  // the zigzag index of the last coefficient coded
        while (nonzero) {
            const int k = std::countr_zero(nonzero);
            nonzero &= nonzero - 1;
            int run = k - last - 1;
            for (; run > 15; run -= 16) ++ac[0xF0];  // ZRL: sixteen zeros
            const int s = category(q[k]);
            ++ac[(run << 4) | s], extraBits += unsigned(s);
            last = k;
        }
        if (last < 63) ++ac[0x00];  // EOB
    }
    int dcUsed = 0, acUsed = 0;
    const double bits = huffmanBits(dc, 17, dcUsed) + huffmanBits(ac, 256, acUsed) + double(extraBits);
    JpegEstimate e;
    // An 0xFF byte of coded data is followed by a stuffed 0x00: about one byte in 256.
    e.entropyBytes = bits / 8 * (1.0 + 1.0 / 256);
    // SOI, JFIF APP0, one DQT, SOF0 of one component, SOS, EOI; a DHT per table (21 + symbols).
    e.headerBytes = 2 + 18 + 69 + 13 + 10 + 2 + 2 * (2 + 2 + 1 + 16) + dcUsed + acUsed;
    e.error = error;
    return e;
}

void reconstructJpeg(const JpegBlocks& blocks, const JpegSteps& steps, std::uint8_t* out) {
    const Tables& t = tables();
    float step[64];
    for (int k = 0; k < 64; ++k) step[k] = float(steps[std::size_t(k)]);
    for (int by = 0; by < blocks.blocksY; ++by)
        for (int bx = 0; bx < blocks.blocksX; ++bx) {
            const std::size_t index = std::size_t(by) * std::size_t(blocks.blocksX) + std::size_t(bx);
            const float* c = blocks.coefficients.data() + index * 64;
            float dequantised[64], natural[64], columnsDone[8][8];
            for (int k = 0; k < 64; ++k) {  // vectorised; then reordered
                const float scaled = c[k] / step[k];
                dequantised[k] = float(int(scaled + (scaled >= 0 ? 0.5f : -0.5f))) * step[k];
            }
            for (int k = 0; k < 64; ++k) natural[t.zigzag[k]] = dequantised[k];
            Row r;
            for (int y = 0; y < 8; ++y) {  // columnsDone[y][v] = Σ_u dct[u][y] · F[u][v]
                Row sum{};
                for (int u = 0; u < 8; ++u) sum += t.dct[u][y] * load(r, natural + u * 8);
                store(sum, columnsDone[y]);
            }
            const int rows = std::min(8, blocks.rows - by * 8), columns = std::min(8, blocks.width - bx * 8);
            for (int y = 0; y < rows; ++y) {  // pixels[y][x] = 128 + Σ_v columnsDone[y][v] · dct[v][x]
                Row sum = Row{} + 128.0f;
                for (int v = 0; v < 8; ++v) sum += columnsDone[y][v] * load(r, t.dct[v]);
                std::uint8_t* row = out + std::size_t(by * 8 + y) * std::size_t(blocks.width) + std::size_t(bx * 8);
                for (int x = 0; x < columns; ++x) row[x] = std::uint8_t(std::clamp(int(sum[x] + 0.5f), 0, 255));
            }
        }
}

}  // namespace ptm::detail
