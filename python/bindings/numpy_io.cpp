#include "numpy_io.hpp"

#include "brickfit/checks.hpp"

#include <cmath>

namespace brickfit::py_io {

std::string describe(const py::array& a) {
  std::string shape = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    shape += std::to_string(a.shape(i)) + (i + 1 < a.ndim() || a.ndim() == 1 ? "," : "");
    if (i + 1 < a.ndim()) shape += " ";
  }
  shape += ")";
  return std::string(py::str(a.dtype())) + " array of shape " + shape;
}

cv::Mat rgb_view(const py::handle& obj, int height, int width, py::object& keep) {
  const std::string expected = "a uint8 array of shape (" + std::to_string(height) + ", " +
                               std::to_string(width) + ", 3) in RGB order";
  // Only the array's kind here; its size against the camera is the core's check (checks.hpp).
  auto a = checked<std::uint8_t>(obj, "rgb", {-1, -1, 3}, expected.c_str());
  keep = a;
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC3,
                 const_cast<std::uint8_t*>(a.data()));
}

cv::Mat depth_view(const py::handle& obj, int height, int width, py::object& keep) {
  const std::string expected = "a float32 array of shape (" + std::to_string(height) + ", " +
                               std::to_string(width) + ") in metres";
  auto a = checked<float>(obj, "depth", {-1, -1}, expected.c_str());
  keep = a;
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_32FC1,
                 const_cast<float*>(a.data()));
}

Eigen::Isometry3d transform_from(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4 ||
      !(a.dtype().kind() == 'f' || a.dtype().kind() == 'i')) {
    throw std::invalid_argument(std::string(name) + ": expected a (4, 4) float array (a rigid transform), got " +
                                (a ? describe(a) : std::string("something else")));
  }
  auto d = real_array<double>(a, name);
  Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(d.data());
  Eigen::Isometry3d T;
  T.matrix() = M;
  validate_transform(T, name);
  return T;
}

Eigen::Matrix3d rotation_from(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (a && a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) return transform_from(obj, name).linear();
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3 || a.dtype().kind() != 'f') {
    throw std::invalid_argument(std::string(name) + ": expected a (3, 3) rotation or (4, 4) transform, got " +
                                (a ? describe(a) : std::string("something else")));
  }
  auto d = real_array<double>(a, name);
  const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d.data());
  validate_rotation(R, name);
  return R;
}

py::array array_arg(const py::object& obj, const char* name) {
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
    a = py::array();
  }
  if (!a) {
    PyErr_Clear();
    throw std::invalid_argument(std::string(name) + ": expected an array of numbers, got " +
                                std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  return a;
}

py::array_t<double> to_numpy(const Eigen::Matrix<double, 6, 6>& covariance) {
  py::array_t<double> out({6, 6});
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(out.mutable_data()) = covariance;
  return out;
}

py::array_t<double> to_numpy(const Eigen::Isometry3d& T) {
  py::array_t<double> out({4, 4});
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.mutable_data()) = T.matrix();
  return out;
}

Cloud::Ptr cloud_from(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != 3 || a.dtype().kind() != 'f') {
    throw std::invalid_argument(std::string(name) + ": expected an (N, 3) float array of points in metres, got " +
                                (a ? describe(a) : std::string("something else")));
  }
  auto f = real_array<float>(a, name);
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(static_cast<size_t>(f.shape(0)));
  const float* p = f.data();
  for (py::ssize_t i = 0; i < f.shape(0); ++i, p += 3) {
    const float limit = static_cast<float>(kMaxCoordinate);
    if (!(std::abs(p[0]) <= limit && std::abs(p[1]) <= limit && std::abs(p[2]) <= limit)) {
      throw std::invalid_argument(std::string(name) + ": expected finite points within " +
                                  std::to_string(static_cast<int>(kMaxCoordinate)) + " m, row " +
                                  std::to_string(i) + " is not");
    }
    cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  }
  return cloud;
}

py::str repr_properties(const py::object& self) {
  const py::object type = py::type::of(self);
  const py::object property = py::module_::import("builtins").attr("property");
  std::string out = std::string(py::str(type.attr("__name__"))) + "(";
  bool first = true;
  for (const auto& item : py::reinterpret_borrow<py::list>(py::module_::import("builtins").attr("dir")(type))) {
    const std::string key = py::str(item);
    if (key.rfind("_", 0) == 0 || !py::isinstance(type.attr(key.c_str()), property)) continue;
    const py::object value = self.attr(key.c_str());
    const std::string text = py::isinstance<py::array>(value)
                                 ? "<" + describe(py::reinterpret_borrow<py::array>(value)) + ">"
                                 : std::string(py::repr(value));
    out += (first ? "" : ", ") + key + "=" + text;
    first = false;
  }
  return py::str(out + ")");
}

py::array_t<float> to_numpy(const Cloud& cloud) {
  py::array_t<float> out({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  float* q = out.mutable_data();
  for (const auto& p : cloud) {
    *q++ = p.x;
    *q++ = p.y;
    *q++ = p.z;
  }
  return out;
}

}  // namespace brickfit::py_io
