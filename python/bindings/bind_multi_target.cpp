// The multi-target tracker (multi_target.hpp): the association, the filters, births and
// coasting behind brickfit.MultiTracker, and its Hungarian method.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "brickfit/multi_target.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;
namespace io = brickfit::py_io;

namespace {

const char* status_name(TargetStatus s) {
  switch (s) {
    case TargetStatus::kTracked: return "tracked";
    case TargetStatus::kOccluded: return "occluded";
    case TargetStatus::kTruncated: return "truncated";
    case TargetStatus::kCoasting: return "coasting";
    case TargetStatus::kNew: return "new";
  }
  return "new";
}

// (K, rows, cols) float64 (K may be 0), or an error naming the argument.
py::array_t<double, py::array::c_style | py::array::forcecast> stack(const py::object& obj, const char* name, py::ssize_t rows,
                                                                     py::ssize_t cols, py::ssize_t k) {
  const auto a = io::real_array<double>(io::array_arg(obj, name), name);
  if (a.ndim() != 3 || a.shape(0) != k || a.shape(1) != rows || a.shape(2) != cols) {
    throw std::invalid_argument(std::string(name) + ": expected a (" + std::to_string(k) + ", " + std::to_string(rows) + ", " +
                                std::to_string(cols) + ") array, got " + io::describe(a));
  }
  return a;
}

py::array_t<double, py::array::c_style | py::array::forcecast> flat(const py::object& obj, const char* name, py::ssize_t k) {
  const auto a = io::real_array<double>(io::array_arg(obj, name), name);
  if (a.ndim() != 1 || a.shape(0) != k) {
    throw std::invalid_argument(std::string(name) + ": expected a (" + std::to_string(k) + ",) array, got " + io::describe(a));
  }
  return a;
}

}  // namespace

void define_multi_target(py::module_& m) {
  m.attr("INFEASIBLE") = kInfeasible;
  m.def(
      "linear_sum_assignment",
      [](const py::object& cost) {
        const auto c = io::real_array<double>(io::array_arg(cost, "cost"), "cost");
        if (c.ndim() != 2) throw std::invalid_argument("cost: expected a 2-D array, got " + io::describe(c));
        const std::vector<double> values(c.data(), c.data() + c.size());
        return linear_sum_assignment(values, static_cast<int>(c.shape(0)), static_cast<int>(c.shape(1)));
      },
      py::arg("cost"),
      "The pairs (row, column) of least total cost, each row and column used at most once; pairs whose cost is "
      "INFEASIBLE or more are left out. Sorted by row.");
  m.def(
      "mahalanobis3",
      [](const Eigen::Matrix3d& S, const Eigen::Vector3d& r) { return mahalanobis3(S, r); }, py::arg("S"), py::arg("r"),
      "r' S^-1 r for a symmetric positive definite 3x3 S; inf when S is not positive definite.");
  m.def(
      "boxes_overlap",
      [](const py::handle& T_a, const py::handle& T_b, const Brick& brick, double share) {
        return boxes_overlap(io::transform_from(T_a, "T_a"), io::transform_from(T_b, "T_b"),
                             Eigen::Vector3d(brick.length, brick.width, brick.height), share);
      },
      py::arg("T_a"), py::arg("T_b"), py::arg("brick"), py::arg("share") = 0.25,
      "Whether two boxes of the brick's size overlap by more than `share` of a footprint (each measured in the other's "
      "frame, the larger taken).");

  py::class_<MultiTargetConfig>(m, "MultiTargetConfig", "The multi-target tracker's settings (multi_target.hpp; MultiConfig's)")
      .def(py::init<>())
      .def_readwrite("gate", &MultiTargetConfig::gate)
      .def_readwrite("gate_floor", &MultiTargetConfig::gate_floor)
      .def_readwrite("yaw_gate", &MultiTargetConfig::yaw_gate)
      .def_readwrite("birth_frames", &MultiTargetConfig::birth_frames)
      .def_readwrite("fuse_gate", &MultiTargetConfig::fuse_gate)
      .def_readwrite("reinit_after", &MultiTargetConfig::reinit_after)
      .def_readwrite("coast_s", &MultiTargetConfig::coast_s)
      .def_readwrite("static_motion", &MultiTargetConfig::static_motion)
      .def_readwrite("process_noise", &MultiTargetConfig::process_noise)
      .def_readwrite("max_position_sigma", &MultiTargetConfig::max_position_sigma)
      .def_readwrite("max_yaw_sigma", &MultiTargetConfig::max_yaw_sigma)
      .def_readwrite("occluded_below", &MultiTargetConfig::occluded_below)
      .def("__repr__", [](const py::object& self) { return io::repr_properties(self); });

  py::class_<MultiTargetTracker>(m, "MultiTargetTracker",
                                 "The association, filters, births and coasting of brickfit.MultiTracker (multi_target.hpp)")
      .def(py::init([](const std::vector<std::array<double, 3>>& sizes, const MultiTargetConfig& config) {
             std::vector<Eigen::Vector3d> s;
             for (const auto& v : sizes) s.emplace_back(v[0], v[1], v[2]);
             return MultiTargetTracker(std::move(s), config);
           }),
           py::arg("sizes"), py::arg("config"))
      .def("reset", &MultiTargetTracker::reset)
      .def(
          "predict",
          [](MultiTargetTracker& t, double dt) {
            if (!std::isfinite(dt) || dt < 0) throw std::invalid_argument("dt: expected a time step >= 0 in seconds, got " + std::to_string(dt));
            t.predict(dt);
          },
          py::arg("dt"))
      .def("prior_yaws", &MultiTargetTracker::prior_yaws)
      .def("__len__", &MultiTargetTracker::size)
      .def(
          "associate",
          [](MultiTargetTracker& t, const py::object& colours, const py::object& T_world_brick, const py::object& covariance,
             const py::object& constrained, const py::object& in_image_fraction, const py::object& visible_fraction,
             double stamp) {
            const auto c = io::real_array<std::int64_t>(io::array_arg(colours, "colours"), "colours");
            if (c.ndim() != 1) throw std::invalid_argument("colours: expected a (K,) array, got " + io::describe(c));
            const py::ssize_t K = c.shape(0);
            const auto T = stack(T_world_brick, "T_world_brick", 4, 4, K);
            const auto C = stack(covariance, "covariance", 6, 6, K);
            const auto con = flat(constrained, "constrained", K);
            const auto img = flat(in_image_fraction, "in_image_fraction", K);
            const auto vis = flat(visible_fraction, "visible_fraction", K);
            if (!std::isfinite(stamp)) throw std::invalid_argument("stamp: expected a time in seconds, got " + std::to_string(stamp));
            std::vector<TargetDetection> ds(static_cast<std::size_t>(K));
            for (py::ssize_t k = 0; k < K; ++k) {
              TargetDetection& d = ds[static_cast<std::size_t>(k)];
              if (c.data()[k] < 0 || c.data()[k] >= static_cast<std::int64_t>(t.size_of_colours())) {
                throw std::invalid_argument("colours[" + std::to_string(k) + "]: expected a colour index in [0, " +
                                            std::to_string(t.size_of_colours()) + "), got " + std::to_string(c.data()[k]));
              }
              d.colour = static_cast<int>(c.data()[k]);
              const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(T.data() + 16 * k);
              const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> V(C.data() + 36 * k);
              if (!M.allFinite() || !V.allFinite()) {
                throw std::invalid_argument("detections[" + std::to_string(k) + "]: expected a finite pose and covariance");
              }
              d.T_world_brick.matrix() = M;
              d.covariance = V;
              d.constrained = con.data()[k] != 0.0;
              d.in_image_fraction = img.data()[k];
              d.visible_fraction = vis.data()[k];
            }
            t.associate(ds, stamp);
          },
          py::arg("colours"), py::arg("T_world_brick"), py::arg("covariance"), py::arg("constrained"),
          py::arg("in_image_fraction"), py::arg("visible_fraction"), py::arg("stamp"),
          "This frame's detections (K of them: colour indices, (K, 4, 4) poses, (K, 6, 6) brick-frame covariances, "
          "flags and fractions) associated, fused, born and merged.")
      .def(
          "report",
          [](MultiTargetTracker& t, const py::handle& T_world_camera) {
            const auto tracks = t.report(io::transform_from(T_world_camera, "T_world_camera"));
            py::list out;
            for (const auto& r : tracks) {
              out.append(py::make_tuple(r.id, r.colour, r.valid, io::to_numpy(r.T_camera_brick), io::to_numpy(r.T_world_brick),
                                        io::to_numpy(r.covariance), status_name(r.status), r.visible_fraction, r.age,
                                        r.detection));
            }
            return out;
          },
          py::arg("T_world_camera"),
          "The confirmed tracks, sorted by id: (id, colour, valid, T_camera_brick, T_world_brick, covariance, status, "
          "visible_fraction, age, detection index or -1).");
}
