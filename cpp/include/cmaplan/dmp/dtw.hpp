#pragma once
// Dynamic time warping between multi-dimensional time series.
//
// A series is a matrix whose rows are samples in time and whose columns are features. The point
// cost is the Euclidean distance between two samples; the DTW distance is the smallest sum of point
// costs over a warping path from (0, 0) to (n-1, m-1) with steps (1, 0), (0, 1) and (1, 1)
// (Sakoe & Chiba 1978). Two solvers:
//
//  - `dtw`: the exact distance, over the whole cost matrix or inside a Sakoe-Chiba band. Without
//    the path it keeps two rows of the shorter series only (O(min(n, m)) memory).
//  - `fastDtw`: FastDTW (Salvador & Chan, "Toward accurate dynamic time warping in linear time and
//    space", Intelligent Data Analysis 11(5), 2007): coarsen both series by halving, solve the
//    coarse problem recursively, project its path to the finer resolution, widen it by `radius`
//    cells and refine by DTW constrained to that window. Approximate: its distance is never below
//    the exact one. Wu & Keogh (TKDE 2020) show that exact banded DTW is usually faster at the
//    lengths used here; FastDTW is kept because the paper's text names it.
//
// Inputs are checked: both series non-empty, the same number (>= 1) of features, finite values.
// Violations throw std::invalid_argument saying what was expected and what was found.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace cmaplan {

/// Rows: samples in time; columns: features. Row-major so that one sample is contiguous.
using Series = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A warping path: pairs (i, j) of matched sample indices, from (0, 0) to (n-1, m-1).
using WarpingPath = std::vector<std::pair<int, int>>;

struct DtwResult {
  double distance = 0;  ///< sum of Euclidean point costs along `path`
  WarpingPath path;     ///< empty unless the path was requested
};

struct DtwSettings {
  /// Sakoe-Chiba band half-width in samples: only cells with |i - j| <= window are visited.
  /// < 0: no band (the whole cost matrix). For series of unequal length the band is widened to
  /// |n - m| so that it always admits a path to (n-1, m-1).
  long window = -1;
  bool return_path = false;  ///< also return the optimal warping path (O(n * band) memory)
};

/// Exact DTW distance (and optionally the warping path) between x (n, d) and y (m, d).
/// A column-major Eigen::MatrixXd is accepted too (converted to row-major on the way in).
DtwResult dtw(const Eigen::Ref<const Series>& x, const Eigen::Ref<const Series>& y, const DtwSettings& settings = {});

/// Exact DTW distance only; `window` as in DtwSettings.
double dtwDistance(const Eigen::Ref<const Series>& x, const Eigen::Ref<const Series>& y, long window = -1);

/// FastDTW (Salvador & Chan 2007) with the given radius (>= 0; the paper's experiments use 0-100,
/// larger is closer to exact). Always computes the path internally; `return_path` keeps it.
DtwResult fastDtw(const Eigen::Ref<const Series>& x, const Eigen::Ref<const Series>& y, long radius = 1,
                  bool return_path = false);

/// Sum of Euclidean point costs along a given warping path (checks that the path is a valid
/// warping path for an (n, m) problem: starts at (0, 0), ends at (n-1, m-1), unit monotone steps).
double warpingPathCost(const Eigen::Ref<const Series>& x, const Eigen::Ref<const Series>& y, const WarpingPath& path);

}  // namespace cmaplan
