// The occluded-disc model: a marker of known edge radius partly covered by a straight-edged
// occluder (a limb's outline, locally straight at the marker's scale) or cut by the image border,
// fitted to the marker-ness pixels around its blob so that what is left of it fixes the centre.
#pragma once

#include <opencv2/core.hpp>

#include "tracker/blob_detector.h"

namespace sagitta {

struct OccludedDiscFit {
  bool ok = false;        // converged with the centre within a radius of the blob's centroid
  cv::Point2d center;     // disc centre, px (full image)
  double covered = 0.0;   // fraction of the disc hidden by the occluder or outside the image
  double outside = 0.0;   // the part of `covered` outside the image
  double rms = 0.0;       // RMS intensity residual of the model, grey levels
  double contrast = 0.0;  // fitted marker plateau minus background
};

// Model fit of a partly covered marker to `blob.patch`: intensity =
//   arm + (bg - arm) U + (peak - bg) U D, with D = S((radius - |x - c|) / s_d) the blurred disc and
// U = S((n.(x - c) + d) / s_o) the uncovered half-plane (S the logistic function). Unknowns:
// centre c, edge direction n, edge offset d, the three levels and the two blur scales (in
// [0.2, 3] px); a Ceres least-squares problem (analytic Jacobian, one residual per pixel within
// radius + 3 px of the centroid) solved from several starts (no occluder; an edge from each of 8
// directions), the best fit kept. The disc is the known (tracked) radius at the refinement level.
// `image` is the full image rectangle: parts of the disc outside it count as covered.
OccludedDiscFit FitOccludedDisc(const Blob& blob, double radius, cv::Rect image);

}  // namespace sagitta
