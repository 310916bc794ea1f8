// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file hsh_fit.hpp
/// Fitting HSH .rti images (hemispherical harmonics of order 2 or 3) from photographs taken
/// under known light directions, beside the PTM fitter of fit.hpp (see docs/fitting.md, "HSH").
///
/// Model: per pixel and colour band, I(l) = Σ_t c_t·H_t(l) with the HSH basis of rti.hpp
/// (hshBasis; 4 terms for order 2, 9 for order 3). Photos are ImageViews as for fitPtm.
///
/// The fit is a ridge-regularised least squares whose ridge strength and whose byte quantisation
/// (each term's range) are chosen together by the error of the file as it will be written: the
/// fitter keeps, per pixel, the normal-equation sums b = Aᵀ·I and s = |I|² from which the error
/// of *any* coefficient vector c at the input lights is cᵀAᵀA·c − 2cᵀb + s, exactly, without the
/// photos (the clamp of relighting can only lower it). A 9-term fit from 12–50 lights is
/// ill-conditioned; plain least squares then has a few huge coefficients that stretch every
/// term's byte range, and a small ridge keeps the written file close to the float optimum.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ptm/fit.hpp"
#include "ptm/rti.hpp"

namespace ptm {

/// HSH fitting parameters: the ones shared with the PTM fit (FitSampleParams in fit.hpp: trims,
/// linearize, gains, near lights, exec; near lights not with trimming here) and the HSH fit's own.
struct HshFitParams : FitSampleParams {
    int order = 3;  ///< 2 (4 terms per band) or 3 (9 terms)
    /// Candidate ridge strengths, relative to the mean diagonal of AᵀA (applied to every term
    /// but the constant H0). Empty: a default ladder from 0 to 0.1. The one giving the smallest
    /// written-file error is used.
    std::vector<double> ridges;
};

/// What the fitter chose and what it predicts for the written file (at the input lights,
/// in [0,1] units, before the relighting clamp, over all pixels and bands).
struct HshFitSummary {
    double ridge = 0;             ///< the chosen relative ridge strength
    double clip = 0;              ///< fraction of values clipped at each end of a term's byte range
    double writtenRmse = 0;       ///< the quantised coefficients (the file)
    double floatRmse = 0;         ///< the same ridge, unquantised
    double leastSquaresRmse = 0;  ///< plain least squares (ridge 0), unquantised
};

/// The result: an Rti whose coefficients lie exactly on its scale/bias byte grid (writeRti writes
/// it without loss; reading the file back gives these values), and the summary.
struct HshFit {
    Rti rti;
    HshFitSummary summary;
};

/// The fit as the bytes of its .rti file (what writeRti writes for HshFit::rti), and the summary.
struct HshFitFile {
    std::vector<std::uint8_t> bytes;
    HshFitSummary summary;
};

/// Streaming HSH fitter, the same calling pattern as ptm::Fitter. Memory: the normal-equation
/// sums Aᵀ·I, 3·terms values per pixel independent of N: 16-bit for 8- and 16-bit photos (kept
/// in a whitened form whose rounding adds at most 0.012 levels of 255 in quadrature to the RMS
/// error at the input lights of a least-squares fit, for unit gains), floats for 32-bit float photos and near lights;
/// plus N bits per pixel with trimming. finishFile(path) streams the file's bytes to disk (nothing more held),
/// finishFile() returns them (3·terms per pixel), finish() decodes them into an Rti as well. The
/// ridge and the byte ranges are chosen on a sample of the pixels; the ranges are then taken over
/// every pixel at the chosen ridge. The bytes never depend on the thread count, nor on whether rows
/// come whole or band by band, through add() (photos of a row in index order) or addAll().
class HshFitter {
public:
    /// Validates everything before any work (ptm::Error): size, order, lights (checkLights),
    /// near lights (checkNearLights), trim counts (N − trimDark − trimBright ≥ terms), gains, ridges (finite, ≥ 0).
    HshFitter(int width, int height, std::span<const Vec3> lights, HshFitParams options = {});
    ~HshFitter();
    HshFitter(HshFitter&&) noexcept;
    HshFitter& operator=(HshFitter&&) noexcept;

    int width() const noexcept;
    int height() const noexcept;
    int terms() const noexcept;

    /// Adds rows [y0, y0 + rows.height) of image `index`; each row of each image once, any order.
    /// Not available with trimming.
    void add(int index, const ImageView& rows, int y0 = 0);
    /// Adds rows [y0, y0 + h) of all N images at once; required for trimming.
    void addAll(std::span<const ImageView> views, int y0 = 0);
    /// Chooses ridge and quantisation, returns the fit. Throws if some rows were never added.
    HshFit finish();
    /// As finish(), but returns the .rti file's bytes rather than the decoded coefficients (a
    /// quarter of their memory): write them with writeFileAtomically.
    HshFitFile finishFile();
    /// As finishFile(), but writes the .rti to `path` (atomically) as its bytes are made.
    HshFitSummary finishFile(const std::string& path);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// One call: all images in memory.
HshFit fitHsh(std::span<const ImageView> images, std::span<const Vec3> lights, const HshFitParams& options = {});

/// Streams the photos against an HSH image relit (clamped to [0,1], as relightFloat) at each
/// light: the error of the file as written, in the fit's encoding and gains.
class HshEvaluator {
public:
    HshEvaluator(const Rti& rti, std::span<const Vec3> lights, const HshFitParams& options, bool errorImage = false);
    ~HshEvaluator();
    HshEvaluator(const HshEvaluator&) = delete;
    HshEvaluator& operator=(const HshEvaluator&) = delete;
    void add(int index, const ImageView& rows, int y0 = 0);
    /// imageRmse, rmse and (if asked) errorImage; no leave-one-out.
    FitReport report() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace ptm
