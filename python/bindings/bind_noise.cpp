// The simulated depth noise (brickfit::apply_depth_noise): numpy images in and out, the
// random draws made by the caller (brickfit.sim.noise.KinectNoise keeps numpy's stream).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "brickfit/depth_noise.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;
namespace io = brickfit::py_io;

namespace {
using Image = py::array_t<double, py::array::c_style>;

Image image_arg(const py::object& obj, const char* name) {
  return io::checked<double>(obj, name, {-1, -1}, "a float64 array of shape (H, W)");
}

const double* draws_arg(const py::object& obj, const char* name, bool used, const Image& depth, Image& keep) {
  if (!used) return nullptr;
  keep = image_arg(obj, name);
  if (keep.shape(0) != depth.shape(0) || keep.shape(1) != depth.shape(1)) {
    throw std::invalid_argument(std::string(name) + ": expected the depth's shape (" + std::to_string(depth.shape(0)) +
                                ", " + std::to_string(depth.shape(1)) + "), got " + io::describe(keep));
  }
  return keep.data();
}
}  // namespace

void define_noise(py::module_& m) {
  m.def(
      "apply_depth_noise",
      [](const py::object& depth_obj, double fx, double fy, double cx, double cy, const py::object& shift_u_obj,
         const py::object& shift_v_obj, const py::object& axial_obj, double baseline, double disparity_step,
         double min_range, double max_range, double max_incidence, bool lateral, bool axial, bool quantise) {
        DepthNoiseModel model{baseline, disparity_step, min_range, max_range, max_incidence, axial, lateral, quantise};
        model.validate();
        const Image depth = image_arg(depth_obj, "depth");
        Image keep_u, keep_v, keep_a;
        const double* su = draws_arg(shift_u_obj, "shift_u", lateral, depth, keep_u);
        const double* sv = draws_arg(shift_v_obj, "shift_v", lateral, depth, keep_v);
        const double* sa = draws_arg(axial_obj, "axial_draws", axial, depth, keep_a);
        const int h = static_cast<int>(depth.shape(0)), w = static_cast<int>(depth.shape(1));
        py::array_t<float> out({depth.shape(0), depth.shape(1)});
        Image work({static_cast<py::ssize_t>(2), depth.shape(0), depth.shape(1)});
        const double* d = depth.data();
        float* o = out.mutable_data();
        double* scratch = work.mutable_data();
        {
          py::gil_scoped_release release;
          apply_depth_noise(model, d, h, w, fx, fy, cx, cy, su, sv, sa, scratch, o);
        }
        return out;
      },
      py::arg("depth"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("shift_u"),
      py::arg("shift_v"), py::arg("axial_draws"), py::arg("baseline"), py::arg("disparity_step"),
      py::arg("min_range"), py::arg("max_range"), py::arg("max_incidence"), py::arg("lateral"), py::arg("axial"),
      py::arg("quantise"),
      "The Kinect-like noisy depth (float32, 0 = no data) of a float64 depth image; the draws "
      "(standard normal, the depth's shape) for the parts the model uses, None for the others.");
  m.def(
      "incidence_angle",
      [](const py::object& depth_obj, double fx, double fy, double cx, double cy) {
        const Image depth = image_arg(depth_obj, "depth");
        py::array_t<double> theta({depth.shape(0), depth.shape(1)});
        const double* d = depth.data();
        double* t = theta.mutable_data();
        const int h = static_cast<int>(depth.shape(0)), w = static_cast<int>(depth.shape(1));
        {
          py::gil_scoped_release release;
          incidence_angle(d, h, w, fx, fy, cx, cy, t);
        }
        return theta;
      },
      py::arg("depth"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
      "Each pixel's angle (rad) between its ray and the surface normal (float64 depth, 0 = none).");
}
