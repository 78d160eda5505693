// The tracker and its per-frame estimate.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "brickfit/tracker.hpp"
#include "locked.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;
namespace io = brickfit::py_io;

namespace {
using PyTracker = io::Locked<Tracker>;  // one Tracker, several threads: calls are serialised
py::tuple rect_tuple(const cv::Rect& r) { return py::make_tuple(r.x, r.y, r.width, r.height); }
}  // namespace

void define_tracker(py::module_& m) {
  py::class_<Estimate>(m, "Estimate")
      .def_readonly("valid", &Estimate::valid)
      .def_readonly("reinitialized", &Estimate::reinitialized)
      .def_readonly("observation_rejected", &Estimate::observation_rejected)
      .def_readonly("used_roi", &Estimate::used_roi)
      .def_readonly("truncated", &Estimate::truncated)
      .def_property_readonly("status", [](const Estimate& e) { return status_name(e.status); },
                             "ok, no_brick, truncated, too_few_points, fit_rejected or not_converged")
      .def_property_readonly("pose", [](const Estimate& e) { return io::to_numpy(e.T_camera_brick); })
      .def_property_readonly("pose_icp", [](const Estimate& e) { return io::to_numpy(e.T_camera_brick_icp); })
      .def_property_readonly("pose_fit", [](const Estimate& e) { return io::to_numpy(e.T_camera_brick_fit); },
                             "T_camera_brick of this frame's fit (ICP, then the refinement), before the filter")
      .def_property_readonly("pose_world", [](const Estimate& e) { return io::to_numpy(e.T_world_brick); },
                             "T_world_brick, when update() was given T_world_camera (else the identity)")
      .def_property_readonly("pose_covariance", [](const Estimate& e) { return Eigen::MatrixXd(e.pose_covariance); },
                             "(6, 6) covariance of the fit in the brick frame, [x y z rx ry rz] (m, rad); "
                             "zeros without the refinement")
      .def_property_readonly("depth_only_sigma", [](const Estimate& e) { return Eigen::VectorXd(e.depth_only_sigma); },
                             "(6,) standard deviations depth alone would give (brick frame): its weak axes")
      .def_readonly("refined", &Estimate::refined)
      .def_readonly("icp_converged", &Estimate::icp_converged)
      .def_readonly("region_clipped", &Estimate::region_clipped)
      .def_readonly("world_filter", &Estimate::world_filter)
      .def_readonly("outline_points", &Estimate::outline_points)
      .def_readonly("edge_rms", &Estimate::edge_rms)
      .def_readonly("refine_iterations", &Estimate::refine_iterations)
      .def_readonly("classified_pixels", &Estimate::classified_pixels)
      .def_property_readonly("state", [](const Estimate& e) { return Eigen::VectorXd(e.state); })
      .def_property_readonly("covariance", [](const Estimate& e) { return Eigen::MatrixXd(e.covariance); })
      .def_readonly("rms", &Estimate::rms)
      .def_readonly("inlier_ratio", &Estimate::inlier_ratio)
      .def_readonly("silhouette_iou", &Estimate::silhouette_iou)
      .def_readonly("silhouette_offset", &Estimate::silhouette_offset)
      .def_readonly("iterations", &Estimate::iterations)
      .def_readonly("pixel_count", &Estimate::pixel_count)
      .def_readonly("point_count", &Estimate::point_count)
      .def_readonly("view_angle", &Estimate::view_angle)
      .def_property_readonly("bbox", [](const Estimate& e) { return rect_tuple(e.bbox); })
      .def_property_readonly("roi", [](const Estimate& e) { return rect_tuple(e.roi); })
      .def_property_readonly("times", [](const Estimate& e) {
        py::dict d;
        d["segmentation"] = e.times.segmentation;
        d["back_projection"] = e.times.back_projection;
        d["model"] = e.times.model;
        d["icp"] = e.times.icp;
        d["refine"] = e.times.refine;
        d["filter"] = e.times.filter;
        d["total"] = e.times.total;
        return d;
      })
      .def("__repr__", [](const Estimate& e) {
        const auto p = e.T_camera_brick.translation();
        return std::string("Estimate(valid=") + (e.valid ? "True" : "False") + ", status='" + status_name(e.status) +
               "', centre=(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) +
               ") m, rms=" + std::to_string(e.rms) + " m, points=" + std::to_string(e.point_count) + ")";
      });

  py::class_<PyTracker>(m, "Tracker")
      .def(py::init<const CameraIntrinsics&, const Brick&, const TrackerConfig&>(), py::arg("camera"),
           py::arg("brick"), py::arg_v("config", TrackerConfig{}, "TrackerConfig()"))
      .def(
          "update",
          [](PyTracker& t, const py::handle& rgb, const py::handle& depth, const py::object& T_world_camera,
             const py::object& stamp) {
            const CameraIntrinsics& cam = t.camera();
            py::object keep_rgb, keep_depth;
            const cv::Mat rgb_m = io::rgb_view(rgb, cam.height, cam.width, keep_rgb);
            const cv::Mat depth_m = io::depth_view(depth, cam.height, cam.width, keep_depth);
            std::optional<Eigen::Isometry3d> T;
            if (!T_world_camera.is_none()) T = io::transform_from(T_world_camera, "T_world_camera");
            double s = std::numeric_limits<double>::quiet_NaN();
            if (!stamp.is_none()) {
              s = stamp.cast<double>();
              if (!std::isfinite(s)) throw std::invalid_argument("stamp: expected a finite time in seconds");
            }
            return io::locked(t, [&] { return t.update(rgb_m, depth_m, T ? &*T : nullptr, s); });
          },
          py::arg("rgb"), py::arg("depth"), py::arg("T_world_camera") = py::none(),
          py::arg("stamp") = py::none())
      .def("reset", [](PyTracker& t) { io::locked(t, [&] { t.reset(); }); })
      .def(
          "thesis_rms",
          [](const PyTracker& t, const py::handle& depth) {
            py::object keep;
            const cv::Mat d = io::depth_view(depth, t.camera().height, t.camera().width, keep);
            return io::locked(t, [&] { return t.thesis_rms(d); });
          },
          py::arg("depth"),
          "eq. (12) in the thesis's direction for the last valid fit (metres, NaN without one): every point of the "
          "model generated at the fitted pose to its closest point among all the (eroded) component's pixels "
          "back-projected from depth (the last frame's). On demand, a few ms.")
      .def("mask",
           [](const PyTracker& t) {
             const CameraIntrinsics& cam = t.camera();
             cv::Mat mask;
             io::locked(t, [&] { t.segmenter().full_mask(mask, cv::Size(cam.width, cam.height)); });
             py::array_t<bool> out({cam.height, cam.width});
             bool* q = out.mutable_data();
             for (size_t i = 0, n = static_cast<size_t>(cam.width) * cam.height; i < n; ++i) q[i] = mask.data[i] != 0;
             return out;
           })
      .def("scene_points", [](const PyTracker& t) { return io::to_numpy(io::locked(t, [&] { return t.scene_points(); })); })
      .def("model_points", [](const PyTracker& t) { return io::to_numpy(io::locked(t, [&] { return t.model_points(); })); })
      .def_property_readonly("camera", &Tracker::camera)
      .def_property_readonly("brick", &Tracker::brick)
      .def_property_readonly("config", &Tracker::config, py::return_value_policy::copy,
                             "A copy of the configuration in use (changing it changes nothing).")
      .def("__repr__", [](const PyTracker& t) {
        return "Tracker(mode='" + mode_name(t.config().mode) + "', brick='" + t.brick().name + "', " +
               std::to_string(t.camera().width) + "x" + std::to_string(t.camera().height) + ")";
      });
}
