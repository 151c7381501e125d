// Exact (full or Sakoe-Chiba banded) DTW and FastDTW (Salvador & Chan 2007).
//
// The kernels work row by row over x: for row i the visited columns of y form one contiguous range
// [lo_i, hi_i] whose ends never decrease with i (true for a band and for FastDTW's projected
// window). The point costs of a row are computed first, feature by feature over a column-major
// copy of y, so that the compiler vectorises them; the recurrence then runs as a short min-plus
// scan along the row.

#include "cmaplan/dmp/dtw.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "cmaplan/errors.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using SeriesRef = Eigen::Ref<const Series>;

void checkFinite(const SeriesRef& s, const char* which, const char* what) {
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    if (!s.row(i).allFinite()) {
      throw std::invalid_argument(std::string(what) + ": expected finite values, got NaN or infinity in row " +
                                  std::to_string(i) + " of the " + which + " series");
    }
  }
}

void checkSeries(const SeriesRef& x, const SeriesRef& y, const char* what) {
  require(x.rows() > 0 && y.rows() > 0, std::string(what) + ": expected non-empty series, got " +
                                            std::to_string(x.rows()) + " and " + std::to_string(y.rows()) + " rows");
  require(x.cols() > 0, std::string(what) + ": expected at least one feature (column), got 0");
  require(x.cols() == y.cols(), std::string(what) + ": expected both series to have the same number of features, got " +
                                    std::to_string(x.cols()) + " and " + std::to_string(y.cols()) + " columns");
  require(x.rows() < std::numeric_limits<int>::max() && y.rows() < std::numeric_limits<int>::max(),
          std::string(what) + ": series too long");
  checkFinite(x, "first", what);
  checkFinite(y, "second", what);
}

/// Visited column range of every row of x: [lo[i], hi[i]], both non-decreasing in i.
struct Window {
  std::vector<int> lo, hi;
};

/// Sakoe-Chiba band |i - j| <= w, widened to |n - m| so that (n-1, m-1) stays reachable.
struct Band {
  int w, m;
  int lo(int i) const { return std::max(0, i - w); }
  int hi(int i) const { return std::min(m - 1, i + w); }
};

int effectiveBand(long window, Eigen::Index n, Eigen::Index m) {
  const long longest = static_cast<long>(std::max(n, m));
  if (window < 0 || window >= longest) return static_cast<int>(longest);
  return static_cast<int>(std::max<long>(window, std::labs(static_cast<long>(n - m))));
}

/// out[j - lo] = |x_i - y_j| for j in [lo, hi]; `ycol` is y in column-major order (m, d).
void pointCostsPortable(const double* xi, const Eigen::MatrixXd& ycol, int lo, int hi, double* out) {
  const int len = hi - lo + 1;
  const Eigen::Index d = ycol.cols();
  {
    const double* yk = ycol.col(0).data() + lo;
    const double xk = xi[0];
    for (int j = 0; j < len; ++j) {
      const double t = xk - yk[j];
      out[j] = t * t;
    }
  }
  for (Eigen::Index k = 1; k < d; ++k) {
    const double* yk = ycol.col(k).data() + lo;
    const double xk = xi[k];
    for (int j = 0; j < len; ++j) {
      const double t = xk - yk[j];
      out[j] += t * t;
    }
  }
  // Eigen's packet sqrt vectorises where std::sqrt would not (errno handling).
  Eigen::Map<Eigen::ArrayXd> row(out, len);
  row = row.sqrt();
}

// Define CMAPLAN_DTW_PORTABLE to build without the AVX2 kernel (e.g. to test the portable one).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(CMAPLAN_DTW_PORTABLE)
#define CMAPLAN_DTW_AVX2 1
// The point costs are half of the work of a banded DTW; AVX2 with FMA does them 1.5x faster than
// the SSE2 baseline the library is compiled for. Chosen at run time, so the binary stays portable.
__attribute__((target("avx2,fma"))) void pointCostsAvx2(const double* xi, const Eigen::MatrixXd& ycol, int lo, int hi,
                                                        double* out) {
  const int len = hi - lo + 1;
  const int d = static_cast<int>(ycol.cols());
  const Eigen::Index m = ycol.rows();
  const double* y = ycol.data() + lo;
  int j = 0;
  for (; j + 4 <= len; j += 4) {
    __m256d acc = _mm256_setzero_pd();
    for (int k = 0; k < d; ++k) {
      const __m256d t = _mm256_sub_pd(_mm256_set1_pd(xi[k]), _mm256_loadu_pd(y + k * m + j));
      acc = _mm256_fmadd_pd(t, t, acc);
    }
    _mm256_storeu_pd(out + j, _mm256_sqrt_pd(acc));
  }
  for (; j < len; ++j) {
    double acc = 0;
    for (int k = 0; k < d; ++k) {
      const double t = xi[k] - y[k * m + j];
      acc += t * t;
    }
    out[j] = std::sqrt(acc);
  }
}

bool haveAvx2() { return activeInstructionSet() >= InstructionSet::Avx2; }
#endif

void pointCosts(const double* xi, const Eigen::MatrixXd& ycol, int lo, int hi, double* out) {
#ifdef CMAPLAN_DTW_AVX2
  if (haveAvx2()) return pointCostsAvx2(xi, ycol, lo, hi, out);
#endif
  pointCostsPortable(xi, ycol, lo, hi, out);
}

/// Distance only, two rolling rows over y's columns: O(m) memory. `ranges` gives lo(i), hi(i).
///
/// Rows are processed in pairs (i, i+1), row i+1 one column behind row i, so that the two serial
/// min-plus chains along the rows overlap in the pipeline (the chain, not arithmetic, bounds the
/// speed). Row i reads row i-1 from `prev` just before row i+1 overwrites that entry.
template <typename Ranges>
double rollingDtw(const SeriesRef& x, const Eigen::MatrixXd& ycol, const Ranges& ranges) {
  const int n = static_cast<int>(x.rows());
  const int m = static_cast<int>(ycol.rows());
  // Entry j + 1 holds column j; entry 0 is the virtual column -1. Invariant between rows: outside
  // the range of the row a buffer holds, every entry is infinite.
  std::vector<double> buf_a(m + 1, kInf), buf_b(m + 1, kInf), cost0(m), cost1(m);
  double* const cur = buf_a.data() + 1;   // rows i (even)
  double* const prev = buf_b.data() + 1;  // rows i - 1 and i + 1 (odd)
  prev[-1] = 0;                           // virtual cell (-1, -1) starts every path
  int stale_cur = m;                      // range start of the row `cur` still holds (none yet)
  int stale_prev = -1;                    // ... and `prev` (the virtual row -1)
  auto step = [](double cost, double diag, double up, double left) {
    return std::min(cost + std::min(diag, up), left + cost);
  };
  int i = 0;
  for (; i + 1 < n; i += 2) {
    const int lo0 = ranges.lo(i), hi0 = ranges.hi(i), lo1 = ranges.lo(i + 1), hi1 = ranges.hi(i + 1);
    for (int j = stale_cur; j < lo0; ++j) cur[j] = kInf;
    pointCosts(x.row(i).data(), ycol, lo0, hi0, cost0.data());
    pointCosts(x.row(i + 1).data(), ycol, lo1, hi1, cost1.data());
    double left0 = kInf, left1 = kInf;
    for (int j = lo0; j <= hi1 + 1; ++j) {
      if (j <= hi0) {
        left0 = step(cost0[j - lo0], prev[j - 1], prev[j], left0);
        cur[j] = left0;
      }
      const int c = j - 1;
      if (c >= lo1 && c <= hi1) {
        left1 = step(cost1[c - lo1], cur[c - 1], cur[c], left1);
        prev[c] = left1;
      }
    }
    // `prev` held row i-1; its entries before lo1 were read by row i and are stale now.
    for (int j = stale_prev; j < lo1; ++j) prev[j] = kInf;
    stale_cur = lo0;
    stale_prev = lo1;
  }
  if (i == n) return prev[m - 1];
  const int lo = ranges.lo(i), hi = ranges.hi(i);
  for (int j = stale_cur; j < lo; ++j) cur[j] = kInf;
  pointCosts(x.row(i).data(), ycol, lo, hi, cost0.data());
  double left = kInf;
  for (int j = lo; j <= hi; ++j) {
    left = step(cost0[j - lo], prev[j - 1], prev[j], left);
    cur[j] = left;
  }
  return cur[m - 1];
}

/// Distance and path over an explicit window, storing the accumulated cost of every visited cell.
DtwResult windowedDtwPath(const SeriesRef& x, const SeriesRef& y, const Window& window) {
  const int n = static_cast<int>(x.rows());
  const int m = static_cast<int>(y.rows());
  const Eigen::MatrixXd ycol = y;
  std::vector<size_t> offset(n + 1, 0);
  for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + static_cast<size_t>(window.hi[i] - window.lo[i] + 1);
  std::vector<double> acc(offset[n]);
  auto at = [&](int i, int j) {
    if (i < 0 || j < window.lo[i] || j > window.hi[i]) return kInf;
    return acc[offset[i] + static_cast<size_t>(j - window.lo[i])];
  };
  std::vector<double> cost(m);
  for (int i = 0; i < n; ++i) {
    const int lo = window.lo[i], hi = window.hi[i];
    pointCosts(x.row(i).data(), ycol, lo, hi, cost.data());
    double* row = acc.data() + offset[i];
    double left = kInf;
    for (int j = lo; j <= hi; ++j) {
      double best = (i == 0 && j == 0) ? 0.0 : std::min(at(i - 1, j - 1), at(i - 1, j));
      best = std::min(best, left);
      left = cost[j - lo] + best;
      row[j - lo] = left;
    }
  }
  DtwResult result;
  result.distance = at(n - 1, m - 1);
  // Backtrack; on ties prefer the diagonal step (the shortest path among the optimal ones).
  int i = n - 1, j = m - 1;
  result.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const double diag = at(i - 1, j - 1), up = at(i - 1, j), left = (j > 0) ? at(i, j - 1) : kInf;
    if (diag <= up && diag <= left) {
      --i, --j;
    } else if (up <= left) {
      --i;
    } else {
      --j;
    }
    result.path.emplace_back(i, j);
  }
  std::reverse(result.path.begin(), result.path.end());
  return result;
}

Window bandWindow(int n, int m, int w) {
  const Band band{w, m};
  Window window;
  window.lo.resize(n);
  window.hi.resize(n);
  for (int i = 0; i < n; ++i) {
    window.lo[i] = band.lo(i);
    window.hi[i] = band.hi(i);
  }
  return window;
}

/// FastDTW's coarsening: average adjacent pairs of samples (an odd last sample stays as it is).
Series coarsen(const SeriesRef& s) {
  const Eigen::Index n = s.rows(), half = (n + 1) / 2;
  Series out(half, s.cols());
  for (Eigen::Index i = 0; i < half; ++i) {
    out.row(i) = (2 * i + 1 < n) ? Eigen::RowVectorXd(0.5 * (s.row(2 * i) + s.row(2 * i + 1))) : s.row(2 * i);
  }
  return out;
}

/// FastDTW's projection: every coarse cell (I, J) of the path covers the fine cells
/// {2I, 2I+1} x {2J, 2J+1}; the covered set is then widened by `radius` cells in every direction.
Window projectPath(const WarpingPath& coarse, int n, int m, int radius) {
  Window proj;
  proj.lo.assign(n, m);
  proj.hi.assign(n, -1);
  for (const auto& [ci, cj] : coarse) {
    for (int i = 2 * ci; i <= std::min(2 * ci + 1, n - 1); ++i) {
      proj.lo[i] = std::min(proj.lo[i], 2 * cj);
      proj.hi[i] = std::max(proj.hi[i], std::min(2 * cj + 1, m - 1));
    }
  }
  // Ranges are contiguous and non-decreasing in i, so the square neighbourhood of radius r of
  // row i's cells spans from row (i - r)'s start to row (i + r)'s end.
  Window window;
  window.lo.resize(n);
  window.hi.resize(n);
  for (int i = 0; i < n; ++i) {
    window.lo[i] = std::max(0, proj.lo[std::max(0, i - radius)] - radius);
    window.hi[i] = std::min(m - 1, proj.hi[std::min(n - 1, i + radius)] + radius);
  }
  return window;
}

DtwResult fastDtwRecursive(const SeriesRef& x, const SeriesRef& y, int radius) {
  const int n = static_cast<int>(x.rows()), m = static_cast<int>(y.rows());
  const int min_size = radius + 2;
  if (n <= min_size || m <= min_size) return windowedDtwPath(x, y, bandWindow(n, m, std::max(n, m)));
  const Series xc = coarsen(x), yc = coarsen(y);
  const DtwResult low = fastDtwRecursive(xc, yc, radius);
  return windowedDtwPath(x, y, projectPath(low.path, n, m, radius));
}

}  // namespace

DtwResult dtw(const SeriesRef& x, const SeriesRef& y, const DtwSettings& settings) {
  checkSeries(x, y, "dtw");
  const int n = static_cast<int>(x.rows()), m = static_cast<int>(y.rows());
  const int w = effectiveBand(settings.window, n, m);
  if (settings.return_path) return windowedDtwPath(x, y, bandWindow(n, m, w));
  DtwResult result;
  // The band is symmetric in (i, j): put the shorter series along the rolling rows.
  if (m <= n) {
    result.distance = rollingDtw(x, Eigen::MatrixXd(y), Band{w, m});
  } else {
    result.distance = rollingDtw(y, Eigen::MatrixXd(x), Band{w, n});
  }
  return result;
}

double dtwDistance(const SeriesRef& x, const SeriesRef& y, long window) {
  DtwSettings settings;
  settings.window = window;
  return dtw(x, y, settings).distance;
}

DtwResult fastDtw(const SeriesRef& x, const SeriesRef& y, long radius, bool return_path) {
  checkSeries(x, y, "fastdtw");
  require(radius >= 0, "fastdtw: expected radius >= 0, got " + std::to_string(radius));
  const long longest = static_cast<long>(std::max(x.rows(), y.rows()));
  DtwResult result = fastDtwRecursive(x, y, static_cast<int>(std::min(radius, longest)));
  if (!return_path) result.path.clear();
  return result;
}

double warpingPathCost(const SeriesRef& x, const SeriesRef& y, const WarpingPath& path) {
  checkSeries(x, y, "warpingPathCost");
  const int n = static_cast<int>(x.rows()), m = static_cast<int>(y.rows());
  require(
      !path.empty() && path.front() == std::make_pair(0, 0) && path.back() == std::make_pair(n - 1, m - 1),
      "warpingPathCost: expected a path from (0, 0) to (" + std::to_string(n - 1) + ", " + std::to_string(m - 1) + ")");
  double total = 0;
  for (size_t k = 0; k < path.size(); ++k) {
    const auto [i, j] = path[k];
    if (k > 0) {
      const int di = i - path[k - 1].first, dj = j - path[k - 1].second;
      require(di >= 0 && di <= 1 && dj >= 0 && dj <= 1 && di + dj > 0,
              "warpingPathCost: expected steps (1, 0), (0, 1) or (1, 1), got (" + std::to_string(di) + ", " +
                  std::to_string(dj) + ") at entry " + std::to_string(k));
    }
    total += (x.row(i) - y.row(j)).norm();
  }
  return total;
}

}  // namespace cmaplan
