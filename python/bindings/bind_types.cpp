// Value types and configurations.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"
#include "brickfit/tracker.hpp"
#include "brickfit/checks.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;

namespace {
// Sets the keyword arguments as attributes, so that a config can be built in one call and a
// misspelt option raises instead of being ignored.
void apply_kwargs(py::object self, const py::kwargs& kwargs, const char* type_name) {
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (!py::hasattr(self, key.c_str()) || key.rfind("_", 0) == 0) {
      throw std::invalid_argument(std::string(type_name) + ": unknown option '" + key + "'");
    }
    self.attr(key.c_str()) = item.second;
  }
}

template <typename T>
py::class_<T> config_class(py::module_& m, const char* name, const char* doc) {
  py::class_<T> c(m, name, doc);
  c.def(py::init([name](const py::kwargs& kwargs) {
          auto obj = py::cast(T{});
          apply_kwargs(obj, kwargs, name);
          return obj.template cast<T>();
        }));
  c.def("__repr__", [](const py::object& self) { return brickfit::py_io::repr_properties(self); });
  return c;
}
}  // namespace

void define_types(py::module_& m) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<CameraIntrinsics>(m, "CameraIntrinsics")
      .def(py::init([](double fx, double fy, double cx, double cy, int width, int height) {
             CameraIntrinsics c{fx, fy, cx, cy, width, height};
             c.validate();
             return c;
           }),
           py::arg("fx") = CameraIntrinsics{}.fx, py::arg("fy") = CameraIntrinsics{}.fy,
           py::arg("cx") = CameraIntrinsics{}.cx, py::arg("cy") = CameraIntrinsics{}.cy,
           py::arg("width") = CameraIntrinsics{}.width, py::arg("height") = CameraIntrinsics{}.height,
           "A pinhole camera in OpenCV's optical frame (x right, y down, z forward), pixels.")
      .def("__repr__", [](const py::object& self) { return brickfit::py_io::repr_properties(self); })
      .def_readonly("fx", &CameraIntrinsics::fx)
      .def_readonly("fy", &CameraIntrinsics::fy)
      .def_readonly("cx", &CameraIntrinsics::cx)
      .def_readonly("cy", &CameraIntrinsics::cy)
      .def_readonly("width", &CameraIntrinsics::width)
      .def_readonly("height", &CameraIntrinsics::height);

  py::class_<HsvRange>(m, "HsvRange")
      .def(py::init([](int hue_min, int hue_max, int sat_min, int sat_max, int val_min, int val_max) {
             HsvRange r{hue_min, hue_max, sat_min, sat_max, val_min, val_max};
             r.validate();
             return r;
           }),
           py::arg("hue_min"), py::arg("hue_max"), py::arg("sat_min") = HsvRange{}.sat_min,
           py::arg("sat_max") = HsvRange{}.sat_max, py::arg("val_min") = HsvRange{}.val_min,
           py::arg("val_max") = HsvRange{}.val_max,
           "A window in OpenCV's 8-bit HSV (H in [0, 180), S, V in [0, 255]); hue_min > hue_max wraps around 0.")
      .def("__repr__", [](const py::object& self) { return brickfit::py_io::repr_properties(self); })
      .def_readonly("hue_min", &HsvRange::hue_min)
      .def_readonly("hue_max", &HsvRange::hue_max)
      .def_readonly("sat_min", &HsvRange::sat_min)
      .def_readonly("sat_max", &HsvRange::sat_max)
      .def_readonly("val_min", &HsvRange::val_min)
      .def_readonly("val_max", &HsvRange::val_max)
      .def_property_readonly("wraps", &HsvRange::wraps);

  py::class_<Brick>(m, "Brick")
      .def(py::init([](std::string name, double length, double width, double height, double mass,
                       HsvRange hsv) {
             Brick b{std::move(name), length, width, height, mass, hsv};
             b.validate();
             return b;
           }),
           py::arg("name"), py::arg("length"), py::arg("width"), py::arg("height"),
           py::arg("mass"), py::arg("hsv"), "A brick: sizes in metres (brick frame: x length, y width, z height), kg.")
      .def("__repr__", [](const py::object& self) { return brickfit::py_io::repr_properties(self); })
      .def_static("mbzirc", &Brick::mbzirc, py::arg("colour"),
                  "The MBZIRC 2020 brick of that colour: 'red', 'green', 'blue' or 'orange'.")
      .def_readonly("name", &Brick::name)
      .def_readonly("length", &Brick::length)
      .def_readonly("width", &Brick::width)
      .def_readonly("height", &Brick::height)
      .def_readonly("mass", &Brick::mass)
      .def_readonly("hsv", &Brick::hsv);

  // The names the core accepts, from the core (one list each).
  py::list modes;
  for (const char* name : kModeNames) modes.append(name);
  m.attr("MODES") = py::tuple(modes);
  py::list colours;
  for (const char* name : kColourNames) colours.append(name);
  m.attr("COLOURS") = py::tuple(colours);
  // The largest coordinate (m) a point or translation may have (checks.hpp).
  m.attr("MAX_COORDINATE") = kMaxCoordinate;

  config_class<ModelConfig>(m, "ModelConfig", "Model generation options (eq. 1-2)")
      .def_readwrite("base_interval", &ModelConfig::base_interval)
      .def_readwrite("max_points", &ModelConfig::max_points)
      .def_readwrite("grazing_angle", &ModelConfig::grazing_angle);
  config_class<IcpConfig>(m, "IcpConfig", "PCL ICP options")
      .def_readwrite("max_iterations", &IcpConfig::max_iterations)
      .def_readwrite("max_correspondence_distance", &IcpConfig::max_correspondence_distance)
      .def_readwrite("transformation_epsilon", &IcpConfig::transformation_epsilon)
      .def_readwrite("euclidean_fitness_epsilon", &IcpConfig::euclidean_fitness_epsilon)
      .def_readwrite("use_face_grids", &IcpConfig::use_face_grids)
      .def_readwrite("fused", &IcpConfig::fused,
                     "With the face grids: brickfit's own loop of PCL's point-to-point ICP (the same steps, so the "
                     "same poses, without its per-iteration copies); False: PCL's IterativeClosestPoint");
  config_class<RefineConfig>(m, "RefineConfig", "Refinement against the box and the silhouette (refine.hpp)")
      .def_readwrite("enabled", &RefineConfig::enabled)
      .def_readwrite("max_iterations", &RefineConfig::max_iterations)
      .def_readwrite("step_tolerance", &RefineConfig::step_tolerance)
      .def_readwrite("cost_tolerance", &RefineConfig::cost_tolerance)
      .def_readwrite("depth_sigma_a", &RefineConfig::depth_sigma_a)
      .def_readwrite("depth_sigma_b", &RefineConfig::depth_sigma_b)
      .def_readwrite("pixel_sigma", &RefineConfig::pixel_sigma)
      .def_readwrite("max_edge_points", &RefineConfig::max_edge_points)
      .def_readwrite("huber", &RefineConfig::huber)
      .def_readwrite("max_distance", &RefineConfig::max_distance)
      .def_readwrite("inlier_distance", &RefineConfig::inlier_distance)
      .def_readwrite("use_silhouette", &RefineConfig::use_silhouette);
  config_class<KalmanConfig>(m, "KalmanConfig", "Kalman filter options (eq. 5-6)")
      .def_readwrite("q", &KalmanConfig::q)
      .def_readwrite("r", &KalmanConfig::r)
      .def_readwrite("p0", &KalmanConfig::p0)
      .def_readwrite("reference_interval", &KalmanConfig::reference_interval)
      .def_readwrite("outlier_angle", &KalmanConfig::outlier_angle);
  config_class<TrackerConfig>(m, "TrackerConfig", "Tracker options")
      .def_property(
          "mode", [](const TrackerConfig& c) { return mode_name(c.mode); },
          [](TrackerConfig& c, const std::string& s) { c.mode = parse_mode(s); })
      .def_readwrite("thesis_thresholds", &TrackerConfig::thesis_thresholds,
                     "True: segment with the brick's HSV window as it is (value >= its val_min); False (default): "
                     "its hue and saturation window with value >= value_floor only")
      .def_readwrite("value_floor", &TrackerConfig::value_floor, "0-255: the sensor's noise floor (default 20)")
      .def_readwrite("colour_table", &TrackerConfig::colour_table,
                     "True (default): classify colours by a lookup table over all RGB colours (built once); "
                     "False: convert the region to HSV each frame. The same pixels either way.")
      .def_readwrite("segmentation_budget", &TrackerConfig::segmentation_budget,
                     "Pixels classified per searched region (default 4096): a grid whose step grows with the "
                     "region, edges refined at full resolution; 0: every pixel (the thesis's way)")
      .def_readwrite("model", &TrackerConfig::model)
      .def_readwrite("icp", &TrackerConfig::icp)
      .def_readwrite("refine", &TrackerConfig::refine)
      .def_readwrite("kalman", &TrackerConfig::kalman)
      .def_readwrite("world_frame_filter", &TrackerConfig::world_frame_filter)
      .def_readwrite("measurement_noise_from_fit", &TrackerConfig::measurement_noise_from_fit)
      .def_readwrite("measurement_noise_floor", &TrackerConfig::measurement_noise_floor)
      .def_readwrite("min_pixels", &TrackerConfig::min_pixels)
      .def_readwrite("mask_erosion", &TrackerConfig::mask_erosion)
      .def_readwrite("min_points", &TrackerConfig::min_points)
      .def_readwrite("max_points", &TrackerConfig::max_points)
      .def_readwrite("min_depth", &TrackerConfig::min_depth)
      .def_readwrite("max_depth", &TrackerConfig::max_depth)
      .def_readwrite("max_rms", &TrackerConfig::max_rms)
      .def_readwrite("min_inlier_ratio", &TrackerConfig::min_inlier_ratio)
      .def_readwrite("min_silhouette_iou", &TrackerConfig::min_silhouette_iou)
      .def_readwrite("max_silhouette_offset", &TrackerConfig::max_silhouette_offset)
      .def_readwrite("reject_truncated", &TrackerConfig::reject_truncated)
      .def_readwrite("roi_margin", &TrackerConfig::roi_margin)
      .def_readwrite("roi_margin_pixels", &TrackerConfig::roi_margin_pixels)
      .def_readwrite("frame_interval", &TrackerConfig::frame_interval)
      .def_readwrite("yaw_hypotheses", &TrackerConfig::yaw_hypotheses)
      .def_readwrite("model_reuse_angle", &TrackerConfig::model_reuse_angle)
      .def_readwrite("min_silhouette_offset_pixels", &TrackerConfig::min_silhouette_offset_pixels)
      .def_readwrite("min_corner_depth", &TrackerConfig::min_corner_depth)
      .def_property(
          "single_guess",
          [](const TrackerConfig& c) -> py::object {
            if (!c.single_guess) return py::none();
            return brickfit::py_io::to_numpy(*c.single_guess);
          },
          [](TrackerConfig& c, const py::object& T) {
            if (T.is_none()) {
              c.single_guess.reset();
            } else {
              c.single_guess = brickfit::py_io::transform_from(T, "single_guess");
            }
          });
}
