// Pixel correspondences for `omma measure --correspondences` (file format
// in docs/formats.md): CSV with the header
//   point,eye,x_px,y_px[,sigma_px]
// then one row per view of a point, in the eye's upright pixels; a point's
// first row is its reference eye n2.
#ifndef OMMA_MEASURE_CORRESPONDENCES_H_
#define OMMA_MEASURE_CORRESPONDENCES_H_

#include <map>
#include <string>
#include <vector>

#include "measure/triangulation.h"

namespace omma {

// The sigma of a view when the file has no sigma_px column (px).
inline constexpr double kDefaultCorrespondenceSigmaPx = 0.1;

// Views per point id, each point's in file order. Throws FormatError naming
// the source and the line for a bad row: point and eye non-negative and
// positive integers, pixels within +-1e6, sigma_px in (0, 1000], every
// column present, an eye at most once per point.
std::map<int, std::vector<PointView>> ParseCorrespondences(
    const std::string& text, const std::string& source);
std::map<int, std::vector<PointView>> ReadCorrespondences(
    const std::string& path);

}  // namespace omma

#endif  // OMMA_MEASURE_CORRESPONDENCES_H_
