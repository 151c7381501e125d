// Python bindings: DTW and FastDTW, demonstrations, similarity features and cost.

#include "bindings.hpp"
#include "cmaplan/dmp/demonstration.hpp"
#include "cmaplan/dmp/dtw.hpp"
#include "cmaplan/dmp/similarity.hpp"

namespace cmaplan::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array arrayArg(const py::handle& obj, const char* what) {
  if (obj.is_none()) throw std::invalid_argument(std::string(what) + ": expected an array, got None");
  Array a = Array::ensure(obj);
  if (!a) throw std::invalid_argument(std::string(what) + ": expected an array of numbers");
  return a;
}

/// A time series (n, d), or (n,) read as one feature. Finiteness is checked by the callee, which
/// names the offending row.
Series seriesArg(const py::handle& obj, const char* what) {
  const Array a = arrayArg(obj, what);
  if (a.ndim() == 1) return Eigen::Map<const Series>(a.data(), a.shape(0), 1);
  if (a.ndim() != 2) {
    throw std::invalid_argument(std::string(what) + ": expected an array of shape (n, d) or (n,), got " +
                                std::to_string(a.ndim()) + " dimensions");
  }
  return Eigen::Map<const Series>(a.data(), a.shape(0), a.shape(1));
}

/// A 2-D array with `cols` columns, not checked for finiteness (makeDemonstration names the sample).
Eigen::MatrixXd rawMatrix(const py::handle& obj, long cols, const char* what) {
  const Array a = arrayArg(obj, what);
  if (a.ndim() != 2 || a.shape(1) != cols) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    throw std::invalid_argument(std::string(what) + ": expected shape (n, " + std::to_string(cols) + "), got " + shape +
                                (a.ndim() == 1 ? ",)" : ")"));
  }
  return Eigen::Map<const Series>(a.data(), a.shape(0), a.shape(1));
}

Eigen::VectorXd rawVector(const py::handle& obj, const char* what) {
  const Array a = arrayArg(obj, what);
  if (a.ndim() != 1) {
    throw std::invalid_argument(std::string(what) + ": expected shape (n,), got " + std::to_string(a.ndim()) +
                                " dimensions");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

py::array_t<long> pathToArray(const WarpingPath& path) {
  py::array_t<long> out({static_cast<py::ssize_t>(path.size()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (size_t k = 0; k < path.size(); ++k) {
    view(k, 0) = path[k].first;
    view(k, 1) = path[k].second;
  }
  return out;
}

py::object dtwResult(const DtwResult& r, bool return_path) {
  if (!return_path) return py::float_(r.distance);
  return py::make_tuple(r.distance, pathToArray(r.path));
}

void exposeDtwFunctions(py::module_& m) {
  m.def(
      "dtw",
      [](const py::object& x, const py::object& y, const py::object& window, bool return_path) {
        const Series xs = seriesArg(x, "x"), ys = seriesArg(y, "y");
        DtwSettings settings;
        if (!window.is_none()) {
          settings.window = window.cast<long>();
          if (settings.window < 0) {
            throw std::invalid_argument("window: expected None or a half-width >= 0, got " +
                                        std::to_string(settings.window));
          }
        }
        settings.return_path = return_path;
        DtwResult r;
        {
          py::gil_scoped_release release;
          r = dtw(xs, ys, settings);
        }
        return dtwResult(r, return_path);
      },
      py::arg("x"), py::arg("y"), py::kw_only(), py::arg("window") = py::none(), py::arg("return_path") = false,
      R"doc(Exact dynamic time warping distance with Euclidean point costs.

Parameters
----------
x : array_like, shape (n, d) or (n,)
    First series, rows are samples in time.
y : array_like, shape (m, d) or (m,)
    Second series with the same number of features.
window : int or None
    Sakoe-Chiba band half-width in samples (|i - j| <= window); widened to |n - m| for series of
    unequal length. None: no band.
return_path : bool
    Also return the optimal warping path.

Returns
-------
distance : float
    Smallest sum of ||x_i - y_j|| over warping paths.
path : ndarray of int, shape (k, 2)
    Only with return_path: matched index pairs (i, j) from (0, 0) to (n-1, m-1).
)doc");
  m.def(
      "fastdtw",
      [](const py::object& x, const py::object& y, long radius, bool return_path) {
        const Series xs = seriesArg(x, "x"), ys = seriesArg(y, "y");
        DtwResult r;
        {
          py::gil_scoped_release release;
          r = fastDtw(xs, ys, radius, return_path);
        }
        return dtwResult(r, return_path);
      },
      py::arg("x"), py::arg("y"), py::arg("radius") = 1, py::kw_only(), py::arg("return_path") = false,
      R"doc(FastDTW (Salvador & Chan 2007): approximate DTW in linear time and space.

Coarsens both series by halving, solves the coarse problem recursively, projects the coarse path
to the finer resolution, widens it by `radius` cells and refines within that window. The
distance is never below the exact one.

Parameters
----------
x, y : array_like, shape (n, d) and (m, d), or 1-D
radius : int
    Search radius (>= 0) around the projected path.
return_path : bool
    Also return the warping path (k, 2).

Returns
-------
distance : float, or (distance, path) with return_path.
)doc");
  m.def(
      "warping_path_cost",
      [](const py::object& x, const py::object& y, const py::object& path) {
        const Series xs = seriesArg(x, "x"), ys = seriesArg(y, "y");
        const py::array_t<long, py::array::c_style | py::array::forcecast> p =
            py::array_t<long, py::array::c_style | py::array::forcecast>::ensure(path);
        if (!p || p.ndim() != 2 || p.shape(1) != 2) throw std::invalid_argument("path: expected shape (k, 2)");
        WarpingPath wp;
        for (py::ssize_t k = 0; k < p.shape(0); ++k) {
          wp.emplace_back(static_cast<int>(p.at(k, 0)), static_cast<int>(p.at(k, 1)));
        }
        return warpingPathCost(xs, ys, wp);
      },
      py::arg("x"), py::arg("y"), py::arg("path"),
      "Sum of Euclidean point costs ||x_i - y_j|| along a warping path (k, 2); checks the path.");
}

void exposeDemonstration(py::module_& m) {
  py::class_<Demonstration> cls(m, "Demonstration",
                                "A time-stamped sequence of tool poses (what a movement primitive imitates).\n\n"
                                "Attributes: t (n,) [s], poses (n, 4, 4), positions (n, 3), quaternions (n, 4)\n"
                                "in x, y, z, w order, sign-continuous with the first w >= 0.");
  cls.def(py::init([](const py::object& t, const py::object& poses) {
            return makeDemonstration(rawVector(t, "t"), posesArg(poses, "poses"), "Demonstration");
          }),
          py::arg("t"), py::arg("poses"),
          "From times (n,) and poses (n, 4, 4): strictly increasing finite times, n >= 10.")
      .def_static(
          "from_arrays",
          [](const py::object& t, const py::object& positions, const py::object& quaternions,
             const std::string& source) {
            return makeDemonstration(rawVector(t, "t"), rawMatrix(positions, 3, "positions"),
                                     rawMatrix(quaternions, 4, "quaternions"), source);
          },
          py::arg("t"), py::arg("positions"), py::arg("quaternions"), py::kw_only(), py::arg("source") = "arrays",
          "From t (n,), positions (n, 3) and quaternions (n, 4) in x, y, z, w order, with the CSV loader's\n"
          "checks; errors name `source` and the sample index.")
      .def_static("load_csv", &loadDemonstrationCsv, py::arg("path"),
                  "Read a CSV demonstration (header t,x,y,z,qx,qy,qz,qw). Raises FileNotFoundError, ValueError.")
      .def_static("parse_csv", &parseDemonstrationCsv, py::arg("text"), py::arg("source_name") = "<string>")
      .def("to_csv", &formatDemonstrationCsv, "The CSV text (full precision).")
      .def(
          "save_csv", [](const Demonstration& d, const std::string& path) { saveDemonstrationCsv(d, path); },
          py::arg("path"))
      .def_property_readonly(
          "t", [](const Demonstration& d) { return d.t; }, "Sample times (n,) [s].")
      .def_property_readonly(
          "poses", [](const Demonstration& d) { return posesToArray(d.poses); }, "Tool poses (n, 4, 4).")
      .def_property_readonly("positions", &Demonstration::positions, "Positions (n, 3) [m].")
      .def_property_readonly("quaternions", &Demonstration::quaternions,
                             "Orientations (n, 4), x, y, z, w, sign-continuous, first w >= 0.")
      .def_property_readonly("duration", &Demonstration::duration, "t[-1] - t[0] [s].")
      .def("__len__", &Demonstration::size)
      .def("__repr__", [](const Demonstration& d) {
        return "Demonstration(" + std::to_string(d.size()) + " samples, " + std::to_string(d.duration()) + " s)";
      });
  m.def("load_demonstration_csv", &loadDemonstrationCsv, py::arg("path"),
        "Read a CSV demonstration. Raises FileNotFoundError or ValueError naming the line.");
  m.def("parse_demonstration_csv", &parseDemonstrationCsv, py::arg("text"), py::arg("source_name") = "<string>");
  m.def("save_demonstration_csv", &saveDemonstrationCsv, py::arg("demonstration"), py::arg("path"));
  m.attr("MIN_DEMONSTRATION_SAMPLES") = kMinDemonstrationSamples;
}

void exposeSimilarity(py::module_& m) {
  py::enum_<FeatureSet>(m, "FeatureSet", "Features that similarity_cost compares.")
      .value("TRANSLATION_2D", FeatureSet::Translation2d,
             "radial horizontal distance from the goal, height relative to the goal (the paper's text)")
      .value("ORIENTATION_AWARE", FeatureSet::OrientationAware,
             "squared planar distance and height relative to the final point, quaternion (the authors' code)")
      .value("SHAPE", FeatureSet::Shape,
             "planar distance and height relative to the final point over the motion's extent, quaternion or "
             "symmetry axis (the default)");
  py::enum_<DtwMethod>(m, "DtwMethod", "Exact (optionally banded) DTW or FastDTW.")
      .value("EXACT", DtwMethod::Exact)
      .value("FASTDTW", DtwMethod::FastDtw);
  bindSettings<SimilaritySettings>(
      m, "SimilaritySettings", "Features and DTW variant of similarity_cost.", [](auto& c) {
        c.def_readwrite("features", &SimilaritySettings::features)
            .def_readwrite("downsample", &SimilaritySettings::downsample,
                           "keep every k-th pose; 0: 1 for TRANSLATION_2D, 8 for "
                           "ORIENTATION_AWARE and SHAPE")
            .def_readwrite("symmetry_axis", &SimilaritySettings::symmetry_axis,
                           "SHAPE: a tool-frame axis the tool is symmetric about, or zero")
            .def_readwrite("method", &SimilaritySettings::method)
            .def_readwrite("window", &SimilaritySettings::window, "EXACT: Sakoe-Chiba half-width in samples; < 0: none")
            .def_readwrite("radius", &SimilaritySettings::radius, "FASTDTW radius");
      });
  m.def(
      "similarity_features",
      [](const py::object& poses, const py::object& goal, FeatureSet features, int downsample,
         const py::object& symmetry_axis) {
        SimilaritySettings s;
        s.features = features;
        s.downsample = downsample;
        if (!symmetry_axis.is_none()) s.symmetry_axis = vectorArg(symmetry_axis, 3, "symmetry_axis");
        return similarityFeatures(posesArg(poses, "poses"), poseArg(goal, "goal"), s);
      },
      py::arg("poses"), py::arg("goal"), py::arg("features") = FeatureSet::Shape, py::arg("downsample") = 0,
      py::arg("symmetry_axis") = py::none(),
      R"doc(Similarity features of a tool-pose trajectory.

Parameters
----------
poses : array_like, shape (n, 4, 4)
goal : array_like, shape (4, 4)
    Goal pose of the trajectory (TRANSLATION_2D only; ORIENTATION_AWARE uses the final pose).
features : FeatureSet
downsample : int
    Keep every k-th pose and the last; 0: the feature set's default (1 or 8).
symmetry_axis : array_like, shape (3,), optional
    SHAPE: the tool-frame axis the tool is symmetric about (its direction replaces the quaternion).

Returns
-------
ndarray, shape (n_kept, k)
    TRANSLATION_2D: k = 2, ORIENTATION_AWARE: k = 6, min-max normalised (every column in [0, 1], a
    constant column 0); SHAPE: k = 6, or 5 with a symmetry axis, positions over the motion's extent.
)doc");
  m.def(
      "similarity_cost",
      [](const py::object& rollout, const py::object& rollout_goal, const py::object& templ,
         const py::object& template_goal, const py::object& settings) {
        const std::vector<Pose> a = posesArg(rollout, "rollout_poses"), b = posesArg(templ, "template_poses");
        const Pose ga = poseArg(rollout_goal, "rollout_goal"), gb = poseArg(template_goal, "template_goal");
        const SimilaritySettings s = settings.is_none() ? SimilaritySettings{} : settings.cast<SimilaritySettings>();
        py::gil_scoped_release release;
        return similarityCost(a, ga, b, gb, s);
      },
      py::arg("rollout_poses"), py::arg("rollout_goal"), py::arg("template_poses"), py::arg("template_goal"),
      py::arg("settings") = py::none(),
      R"doc(DTW distance D between a rollout's and the template motion's similarity features.

Parameters
----------
rollout_poses, template_poses : array_like, shape (n, 4, 4) and (m, 4, 4)
rollout_goal, template_goal : array_like, shape (4, 4)
settings : SimilaritySettings or None

Returns
-------
float
    0 for identical trajectories; larger for less similar shapes.
)doc");
}

}  // namespace

void exposeDtw(py::module_& m) {
  exposeDtwFunctions(m);
  exposeDemonstration(m);
  exposeSimilarity(m);
}

}  // namespace cmaplan::python
