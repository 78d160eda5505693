// Checked conversions between numpy arrays and the core's types. Every failure raises
// ValueError (std::invalid_argument) naming the argument, what was expected and what came.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "brickfit/cloud.hpp"

namespace brickfit::py_io {

namespace py = pybind11;

std::string describe(const py::array& a);  // "float64 array of shape (3, 4)"

// An argument as a numpy array, or an error naming it (a ragged list, an object numpy refuses):
// never a null array.
py::array array_arg(const py::object& obj, const char* name);

// `a` converted to a C-contiguous array of T: only from real numbers (bool, int, uint, float;
// never complex or objects), and a failed conversion (out of memory, a warning raised as an
// error) is an error naming the argument, never a null array.
template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> real_array(const py::array& a, const char* name) {
  const char kind = a.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f') {
    throw py::type_error(std::string(name) + ": expected an array of real numbers, got " + describe(a));
  }
  auto out = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!out) throw std::invalid_argument(std::string(name) + ": could not convert the " + describe(a) + " to real numbers");
  return out;
}

// A C-contiguous array of exactly this dtype and shape (-1: any size). Non-contiguous input
// is copied; a wrong dtype or shape raises.
template <typename T>
py::array_t<T, py::array::c_style> checked(const py::handle& obj, const char* name,
                                           std::initializer_list<py::ssize_t> shape,
                                           const char* expected) {
  if (!py::isinstance<py::array>(obj)) {
    throw std::invalid_argument(std::string(name) + ": expected " + expected + ", got " +
                                std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  const auto a = py::reinterpret_borrow<py::array>(obj);
  bool ok = py::isinstance<py::array_t<T>>(a) && a.ndim() == static_cast<py::ssize_t>(shape.size());
  if (ok) {
    int i = 0;
    for (py::ssize_t s : shape) {
      if (s >= 0 && a.shape(i) != s) ok = false;
      ++i;
    }
  }
  if (!ok) throw std::invalid_argument(std::string(name) + ": expected " + expected + ", got " + describe(a));
  auto out = py::array_t<T, py::array::c_style>::ensure(a);
  if (!out) throw std::invalid_argument(std::string(name) + ": could not make a contiguous copy of " + describe(a));
  return out;
}

// (H, W, 3) uint8 RGB and (H, W) float32 metres views, no copy when contiguous. The numpy
// arrays are returned through `keep` and must outlive the views.
cv::Mat rgb_view(const py::handle& obj, int height, int width, py::object& keep);
cv::Mat depth_view(const py::handle& obj, int height, int width, py::object& keep);

Eigen::Isometry3d transform_from(const py::handle& obj, const char* name);
py::array_t<double> to_numpy(const Eigen::Isometry3d& T);
py::array_t<double> to_numpy(const Eigen::Matrix<double, 6, 6>& covariance);  // (6, 6)
Eigen::Matrix3d rotation_from(const py::handle& obj, const char* name);

Cloud::Ptr cloud_from(const py::handle& obj, const char* name);

// "Name(a=1, b=2)" from the object's class's properties (numpy arrays summarised by shape).
py::str repr_properties(const py::object& self);
py::array_t<float> to_numpy(const Cloud& cloud);

}  // namespace brickfit::py_io
