// The pipeline's steps one by one: segmentation, model generation, ICP, initialisation,
// the Kalman filter and the pose parametrisation.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "brickfit/icp.hpp"
#include "brickfit/initialization.hpp"
#include "brickfit/kalman.hpp"
#include "brickfit/model.hpp"
#include "brickfit/pose.hpp"
#include "brickfit/refine.hpp"
#include "brickfit/segmentation.hpp"
#include "brickfit/tracker.hpp"
#include "locked.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;
namespace io = brickfit::py_io;

namespace {
using PySegmenter = io::Locked<Segmenter>;  // one Segmenter, several threads: calls are serialised

cv::Rect rect_from(const py::object& roi) {
  if (roi.is_none()) return {};
  std::tuple<int, int, int, int> t;
  try {
    t = roi.cast<std::tuple<int, int, int, int>>();
  } catch (const py::cast_error&) {
    throw py::type_error("roi: expected None or (x, y, width, height) as 4 ints in pixels, got " +
                         std::string(py::str(py::type::of(roi).attr("__name__"))) + " " +
                         std::string(py::repr(roi)).substr(0, 80));
  }
  const auto [x, y, w, h] = t;
  if (w <= 0 || h <= 0) {
    throw std::invalid_argument("roi: expected (x, y, width, height) with a positive size, got (" +
                                std::to_string(x) + ", " + std::to_string(y) + ", " +
                                std::to_string(w) + ", " + std::to_string(h) + ")");
  }
  return {x, y, w, h};
}

// (N, 2) pixel coordinates (u, v) from any float array of that shape.
std::vector<Eigen::Vector2f> pixels_from(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a || !(a.ndim() == 2 && a.shape(1) == 2) || a.dtype().kind() == 'O') {
    throw std::invalid_argument(std::string(name) + ": expected an (N, 2) array of pixel coordinates (u, v), got " +
                                (a ? io::describe(a) : std::string("something else")));
  }
  const auto f = io::real_array<double>(a, name);
  std::vector<Eigen::Vector2f> out;
  out.reserve(static_cast<size_t>(f.shape(0)));
  const double* p = f.data();
  for (py::ssize_t i = 0; i < f.shape(0); ++i) {
    if (!std::isfinite(p[2 * i]) || !std::isfinite(p[2 * i + 1])) {
      throw std::invalid_argument(std::string(name) + ": expected finite pixel coordinates, row " +
                                  std::to_string(i) + " is not");
    }
    out.emplace_back(static_cast<float>(p[2 * i]), static_cast<float>(p[2 * i + 1]));
  }
  return out;
}

py::array_t<float> pixels_to_numpy(const std::vector<Eigen::Vector2f>& px) {
  py::array_t<float> out({static_cast<py::ssize_t>(px.size()), py::ssize_t{2}});
  float* q = out.mutable_data();
  for (size_t i = 0; i < px.size(); ++i) {
    q[2 * i] = px[i].x();
    q[2 * i + 1] = px[i].y();
  }
  return out;
}

Pose6 pose6_from(const Eigen::VectorXd& v, const char* name) {
  if (v.size() != 6 || !v.allFinite()) {
    throw std::invalid_argument(std::string(name) +
                                ": expected 6 finite values [x, y, z, alpha, beta, theta], got " +
                                std::to_string(v.size()) + " values");
  }
  return v;
}
}  // namespace

void define_pipeline(py::module_& m) {
  py::class_<SegmentationResult>(m, "SegmentationResult")
      .def_readonly("found", &SegmentationResult::found)
      .def_readonly("pixel_count", &SegmentationResult::pixel_count)
      .def_property_readonly("bbox", [](const SegmentationResult& r) {
        return py::make_tuple(r.bbox.x, r.bbox.y, r.bbox.width, r.bbox.height);
      })
      .def("__repr__", [](const py::object& self) { return io::repr_properties(self); });

  py::class_<PySegmenter>(m, "Segmenter")
      .def(py::init([](int budget) {
             auto s = std::make_unique<PySegmenter>();
             s->set_budget(budget);
             return s;
           }),
           py::arg("budget") = 0,
           "budget: pixels classified per searched region (TrackerConfig.segmentation_budget); 0 (default): "
           "every pixel")
      .def_property_readonly("budget", [](const PySegmenter& s) { return s.budget(); })
      .def(
          "segment",
          [](PySegmenter& s, const py::handle& rgb, const HsvRange& hsv, const py::object& roi,
             int min_pixels, int erosion) {
            py::array a = py::array::ensure(rgb);
            if (!a || a.ndim() != 3) {
              throw std::invalid_argument("rgb: expected a uint8 array of shape (H, W, 3), got " +
                                          (a ? io::describe(a) : std::string("something else")));
            }
            py::object keep;
            const cv::Mat view = io::rgb_view(rgb, static_cast<int>(a.shape(0)),
                                              static_cast<int>(a.shape(1)), keep);
            const cv::Rect r = rect_from(roi);
            return io::locked(s, [&] { return s.segment(view, hsv, r, min_pixels, erosion); });
          },
          py::arg("rgb"), py::arg("hsv"), py::arg("roi") = py::none(),
          py::arg("min_pixels") = TrackerConfig{}.min_pixels, py::arg("erosion") = TrackerConfig{}.mask_erosion,
          "HSV threshold, largest connected component (holes filled), then `erosion` pixels off its border.")
      .def(
          "mask",
          [](const PySegmenter& s, int height, int width) {
            cv::Mat mask;
            io::locked(s, [&] { s.full_mask(mask, cv::Size(width, height)); });
            py::array_t<bool> out({height, width});
            bool* q = out.mutable_data();
             for (size_t i = 0, n = static_cast<size_t>(height) * width; i < n; ++i) q[i] = mask.data[i] != 0;
            return out;
          },
          py::arg("height"), py::arg("width"))
      .def(
          "outline",
          [](const PySegmenter& s) {
            std::vector<Eigen::Vector2f> px;
            io::locked(s, [&] { s.outline(px); });
            return pixels_to_numpy(px);
          },
          "The last component's outline pixels (filled, before erosion) as (N, 2) float32 (u, v), without "
          "those on the image's or the searched region's border.")
      .def("clipped_by_region", [](const PySegmenter& s) { return io::locked(s, [&] { return s.clipped_by_region(); }); },
           "True when the last component touches a border of the searched region that is not the image's.")
      .def(
          "back_project",
          [](const PySegmenter& s, const py::handle& depth, const CameraIntrinsics& cam,
             int max_points, float min_depth, float max_depth) {
            py::object keep;
            const cv::Mat d = io::depth_view(depth, cam.height, cam.width, keep);
            Cloud cloud;
            io::locked(s, [&] { s.back_project(d, cam, max_points, min_depth, max_depth, cloud); });
            return io::to_numpy(cloud);
          },
          py::arg("depth"), py::arg("camera"), py::arg("max_points") = TrackerConfig{}.max_points,
          py::arg("min_depth") = TrackerConfig{}.min_depth, py::arg("max_depth") = TrackerConfig{}.max_depth,
          "The last component's pixels with depth, as (N, 3) float32 points in the camera frame (metres).");

  m.def(
      "generate_model",
      [](const Brick& brick, const py::handle& T, const ModelConfig& config) {
        Cloud cloud;
        const Eigen::Isometry3d T_camera_brick = io::transform_from(T, "T_camera_brick");
        ModelInfo info;
        {
          py::gil_scoped_release release;
          info = generate_model(brick, T_camera_brick, config, cloud);
        }
        py::dict d;
        d["view_angle"] = info.view_angle;
        d["faces"] = info.faces;
        d["intervals"] = info.intervals;
        return py::make_tuple(io::to_numpy(cloud), d);
      },
      py::arg("brick"), py::arg("T_camera_brick"), py::arg_v("config", ModelConfig{}, "ModelConfig()"));
  m.def(
      "view_angle",
      [](const py::handle& T) { return view_angle(camera_in_brick(io::transform_from(T, "T_camera_brick"))); },
      py::arg("T_camera_brick"));

  py::class_<IcpResult>(m, "IcpResult")
      .def_property_readonly("T_camera_brick", [](const IcpResult& r) { return io::to_numpy(r.T_camera_brick); })
      .def_readonly("rms", &IcpResult::rms)
      .def_readonly("iterations", &IcpResult::iterations)
      .def_readonly("converged", &IcpResult::converged)
      .def_readonly("inlier_ratio", &IcpResult::inlier_ratio)
      .def("__repr__", [](const py::object& self) { return io::repr_properties(self); });
  m.def(
      "icp",
      [](const py::handle& scene, const py::handle& model, const py::handle& guess,
         const IcpConfig& config) {
        const Cloud::Ptr s = io::cloud_from(scene, "scene_camera");
        const Cloud::Ptr mdl = io::cloud_from(model, "model_brick");
        const Eigen::Isometry3d g = io::transform_from(guess, "T_camera_brick_guess");
        IcpRegistration icp(config);  // validates it
        py::gil_scoped_release release;
        return icp.align(s, mdl, g);
      },
      py::arg("scene_camera"), py::arg("model_brick"), py::arg("T_camera_brick_guess"),
      py::arg_v("config", IcpConfig{}, "IcpConfig()"));

  m.def(
      "icp_to_brick",
      [](const py::handle& scene, const Brick& brick, const py::handle& guess, const ModelConfig& model_config,
         const IcpConfig& config) {
        const Cloud::Ptr s = io::cloud_from(scene, "scene_camera");
        const Eigen::Isometry3d g = io::transform_from(guess, "T_camera_brick_guess");
        brick.validate();
        model_config.validate();
        IcpRegistration icp(config);  // validates it
        py::gil_scoped_release release;
        auto model = std::make_shared<Cloud>();
        const ModelInfo info = generate_model(brick, g, model_config, *model);
        icp.set_model(model, &info);
        return icp.align(s, g);
      },
      py::arg("scene_camera"), py::arg("brick"), py::arg("T_camera_brick_guess"),
      py::arg_v("model_config", ModelConfig{}, "ModelConfig()"), py::arg_v("config", IcpConfig{}, "IcpConfig()"),
      "The tracker's registration step: the model generated at the guess (eq. 1-2), with its face grids for "
      "the correspondences, and ICP from the guess.");

  py::class_<RefineResult>(m, "RefineResult")
      .def_property_readonly("T_camera_brick", [](const RefineResult& r) { return io::to_numpy(r.T_camera_brick); })
      .def_property_readonly("covariance", [](const RefineResult& r) { return Eigen::MatrixXd(r.covariance); },
                             "(6, 6), brick frame, [x y z rx ry rz] (m, rad)")
      .def_property_readonly("depth_only_sigma",
                             [](const RefineResult& r) { return Eigen::VectorXd(r.depth_only_sigma); })
      .def_readonly("iterations", &RefineResult::iterations)
      .def_readonly("converged", &RefineResult::converged)
      .def_readonly("depth_rms", &RefineResult::depth_rms)
      .def_readonly("inlier_rms", &RefineResult::inlier_rms)
      .def_readonly("inlier_ratio", &RefineResult::inlier_ratio)
      .def_readonly("edge_rms", &RefineResult::edge_rms)
      .def_readonly("depth_points", &RefineResult::depth_points)
      .def_readonly("edge_points", &RefineResult::edge_points)
      .def_readonly("ok", &RefineResult::ok)
      .def("__repr__", [](const py::object& self) { return io::repr_properties(self); });
  m.def(
      "refine_pose",
      [](const py::handle& scene, const py::handle& outline, const Brick& brick, const CameraIntrinsics& camera,
         const py::handle& guess, const RefineConfig& config) {
        const Cloud::Ptr s = io::cloud_from(scene, "scene_camera");
        const std::vector<Eigen::Vector2f> px = pixels_from(outline, "outline_px");
        const Eigen::Isometry3d g = io::transform_from(guess, "T_camera_brick_guess");
        brick.validate();
        camera.validate();
        config.validate();
        py::gil_scoped_release release;
        return refine_pose(*s, px, brick, camera, g, config);
      },
      py::arg("scene_camera"), py::arg("outline_px"), py::arg("brick"), py::arg("camera"),
      py::arg("T_camera_brick_guess"), py::arg_v("config", RefineConfig{}, "RefineConfig()"),
      "The registered pose refined against the exact box (the points) and the colour outline (pixels).");

  m.def("default_T_world_camera", [](double pitch) { return io::to_numpy(default_T_world_camera(pitch)); },
        py::arg("pitch") = kDefaultCameraPitch);
  m.def(
      "initial_yaw",
      [](const py::handle& pts, const py::handle& R) {
        const Cloud::Ptr c = io::cloud_from(pts, "points_camera");
        if (c->size() < 3) throw std::invalid_argument("points_camera: expected at least 3 points");
        const Eigen::Matrix3d R_world_camera = io::rotation_from(R, "R_world_camera");
        py::gil_scoped_release release;
        return initial_yaw(*c, R_world_camera);
      },
      py::arg("points_camera"), py::arg("R_world_camera"));
  m.def(
      "initial_pose",
      [](const py::handle& pts, const py::handle& R, double yaw, const Brick& brick, const ModelConfig& model) {
        const Cloud::Ptr c = io::cloud_from(pts, "points_camera");
        if (c->size() < 3) throw std::invalid_argument("points_camera: expected at least 3 points");
        model.validate();
        const Eigen::Matrix3d R_world_camera = io::rotation_from(R, "R_world_camera");
        Eigen::Isometry3d T;
        {
          py::gil_scoped_release release;
          T = initial_pose(*c, R_world_camera, yaw, brick, model);
        }
        return io::to_numpy(T);
      },
      py::arg("points_camera"), py::arg("R_world_camera"), py::arg("yaw"), py::arg("brick"),
      py::arg_v("model", ModelConfig{}, "ModelConfig()"));

  m.def("pose_to_transform",
        [](const Eigen::VectorXd& p) { return io::to_numpy(pose_to_transform(pose6_from(p, "pose"))); },
        py::arg("pose"));
  m.def("transform_to_pose",
        [](const py::handle& T) { return Eigen::VectorXd(transform_to_pose(io::transform_from(T, "T_camera_brick"))); },
        py::arg("T_camera_brick"));
  m.def("long_axis_angle",
        [](const py::handle& a, const py::handle& b) {
          return long_axis_angle(io::rotation_from(a, "R_a"), io::rotation_from(b, "R_b"));
        },
        py::arg("R_a"), py::arg("R_b"));

  py::class_<KalmanFilter>(m, "KalmanFilter")
      .def(py::init<const KalmanConfig&>(), py::arg_v("config", KalmanConfig{}, "KalmanConfig()"))
      .def("reset", [](KalmanFilter& kf, const Eigen::VectorXd& p) { kf.reset(pose6_from(p, "pose")); },
           py::arg("pose"))
      .def("predict", &KalmanFilter::predict, py::arg("dt"))
      .def("update", [](KalmanFilter& kf, const Eigen::VectorXd& p) { return kf.update(pose6_from(p, "measured")); },
           py::arg("measured"))
      .def("innovation",
           [](const KalmanFilter& kf, const Eigen::VectorXd& p) {
             return Eigen::VectorXd(kf.innovation(pose6_from(p, "measured")));
           },
           py::arg("measured"))
      .def_property_readonly("initialized", &KalmanFilter::initialized)
      .def_property_readonly("pose", [](const KalmanFilter& kf) { return Eigen::VectorXd(kf.pose()); })
      .def_property_readonly("state", [](const KalmanFilter& kf) { return Eigen::VectorXd(kf.state()); })
      .def_property_readonly("covariance", [](const KalmanFilter& kf) { return Eigen::MatrixXd(kf.covariance()); })
      .def("__repr__", [](const KalmanFilter& kf) {
        return std::string("KalmanFilter(initialized=") + (kf.initialized() ? "True" : "False") + ")";
      });
}
