#include "numpy_io.hpp"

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
  auto a = checked<std::uint8_t>(obj, "rgb", {height, width, 3}, expected.c_str());
  keep = a;
  return cv::Mat(height, width, CV_8UC3, const_cast<std::uint8_t*>(a.data()));
}

cv::Mat depth_view(const py::handle& obj, int height, int width, py::object& keep) {
  const std::string expected = "a float32 array of shape (" + std::to_string(height) + ", " +
                               std::to_string(width) + ") in metres";
  auto a = checked<float>(obj, "depth", {height, width}, expected.c_str());
  keep = a;
  return cv::Mat(height, width, CV_32FC1, const_cast<float*>(a.data()));
}

Eigen::Isometry3d transform_from(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4 ||
      !(a.dtype().kind() == 'f' || a.dtype().kind() == 'i')) {
    throw std::invalid_argument(std::string(name) + ": expected a (4, 4) float array (a rigid transform), got " +
                                (a ? describe(a) : std::string("something else")));
  }
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(d.data());
  Eigen::Isometry3d T;
  T.matrix() = M;
  if (!M.allFinite()) throw std::invalid_argument(std::string(name) + ": expected finite values");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw std::invalid_argument(std::string(name) +
                                ": expected a rigid transform (rotation block, last row [0, 0, 0, 1])");
  }
  return T;
}

Eigen::Matrix3d rotation_from(const py::handle& obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (a && a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) return transform_from(obj, name).linear();
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3 || a.dtype().kind() != 'f') {
    throw std::invalid_argument(std::string(name) + ": expected a (3, 3) rotation or (4, 4) transform, got " +
                                (a ? describe(a) : std::string("something else")));
  }
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d.data());
  if (!R.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0) {
    throw std::invalid_argument(std::string(name) + ": expected a rotation matrix");
  }
  return R;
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
  auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(static_cast<size_t>(f.shape(0)));
  const float* p = f.data();
  for (py::ssize_t i = 0; i < f.shape(0); ++i, p += 3) {
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) {
      throw std::invalid_argument(std::string(name) + ": expected finite points, row " +
                                  std::to_string(i) + " is not");
    }
    cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  }
  return cloud;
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
