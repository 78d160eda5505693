// Many bricks at once: the one-pass labeller of every colour (colour_labeller.hpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "brickfit/colour_labeller.hpp"
#include "locked.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;
namespace io = brickfit::py_io;

namespace {
using PyLabeller = io::Locked<ColourLabeller>;
}

void define_multi(py::module_& m) {
  py::class_<ColourComponent>(m, "ColourComponent")
      .def_readonly("colour", &ColourComponent::colour, "index of its colour in the labeller's windows")
      .def_readonly("samples", &ColourComponent::samples, "grid samples in the component")
      .def_property_readonly(
          "bbox", [](const ColourComponent& c) { return py::make_tuple(c.bbox.x, c.bbox.y, c.bbox.width, c.bbox.height); },
          "(x, y, width, height) in full-image pixels")
      .def("__repr__", [](const py::object& self) { return io::repr_properties(self); });

  py::class_<PyLabeller>(m, "ColourLabeller")
      .def(py::init([](const std::vector<HsvRange>& windows) {
             for (const auto& w : windows) w.validate();
             return std::make_unique<PyLabeller>(windows);
           }),
           py::arg("windows"), "One HSV window per colour (at most 8); where they overlap the first wins.")
      .def_property_readonly("colours", [](const PyLabeller& l) { return l.colours(); })
      .def_property_readonly("step", [](const PyLabeller& l) { return l.step(); })
      .def(
          "label",
          [](PyLabeller& l, const py::handle& rgb, int step, int min_samples) {
            py::array a = py::array::ensure(rgb);
            if (!a || a.ndim() != 3) {
              throw std::invalid_argument("rgb: expected a uint8 array of shape (H, W, 3), got " +
                                          (a ? io::describe(a) : std::string("something else")));
            }
            py::object keep;
            const cv::Mat view = io::rgb_view(rgb, static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), keep);
            return io::locked(l, [&] {
              l.label(view, step, min_samples);
              return l.components();
            });
          },
          py::arg("rgb"), py::arg("step") = 2, py::arg("min_samples") = 20,
          "Classifies the pixels of a grid of pitch `step` into the colours, labels every colour's connected "
          "components (8-connected on the grid) and returns those of at least `min_samples` samples, largest first.")
      .def(
          "codes",
          [](const PyLabeller& l) {
            cv::Mat codes;
            io::locked(l, [&] { codes = l.codes().clone(); });
            py::array_t<std::uint8_t> out({codes.rows, codes.cols});
            if (!codes.empty()) std::memcpy(out.mutable_data(), codes.data, codes.total());
            return out;
          },
          "The last label()'s grid of colour codes: (rows, cols) uint8, 0 none, c + 1 colour c.")
      .def(
          "points",
          [](const PyLabeller& l, int component, const py::handle& depth, const CameraIntrinsics& cam,
             float min_depth, float max_depth, float depth_jump, float depth_jump_per_m2) {
            py::object keep;
            const cv::Mat d = io::depth_view(depth, cam.height, cam.width, keep);
            std::vector<float> xyz;
            std::vector<std::uint8_t> interior;
            std::vector<std::int32_t> pixels;
            std::vector<float> normals;
            const int n = io::locked(l, [&] {
              return l.points(component, d, cam, min_depth, max_depth, depth_jump, depth_jump_per_m2, xyz, interior, pixels, normals);
            });
            py::array_t<float> nrm({n, 3});
            py::array_t<float> p({n, 3});
            py::array_t<bool> in(n);
            py::array_t<std::int32_t> px(n);
            if (n) {
              std::memcpy(p.mutable_data(), xyz.data(), sizeof(float) * xyz.size());
              for (int k = 0; k < n; ++k) in.mutable_data()[k] = interior[k] != 0;
              std::memcpy(px.mutable_data(), pixels.data(), sizeof(std::int32_t) * pixels.size());
              std::memcpy(nrm.mutable_data(), normals.data(), sizeof(float) * normals.size());
            }
            return py::make_tuple(p, in, px, nrm);
          },
          py::arg("component"), py::arg("depth"), py::arg("camera"), py::arg("min_depth") = 0.3f,
          py::arg("max_depth") = 6.0f, py::arg("depth_jump") = 0.05f, py::arg("depth_jump_per_m2") = 0.0f,
          "The component's samples with a valid depth: (N, 3) float32 points (camera frame, metres), (N,) bool "
          "interior (its four grid neighbours in the component, the depth's second differences across it within depth_jump + depth_jump_per_m2 z^2), (N,) int32 pixel "
          "index v * W + u, (N, 3) float32 normals (camera frame, towards the camera; zero where none was taken: border samples, and interior ones within 3 samples of the component's edge or across a depth edge).");
}
