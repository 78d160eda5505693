// Many bricks at once: the one-pass labeller of every colour (colour_labeller.hpp), the split
// of a colour's points into bricks' parts (footprint.hpp) and the parts' fits (part_fit.hpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <string>

#include "brickfit/checks.hpp"
#include "brickfit/colour_labeller.hpp"
#include "brickfit/footprint.hpp"
#include "brickfit/part_fit.hpp"
#include "locked.hpp"
#include "numpy_io.hpp"

namespace py = pybind11;
using namespace brickfit;
namespace io = brickfit::py_io;

namespace {
using PyLabeller = io::Locked<ColourLabeller>;
}

namespace {
using RowsD = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

using io::array_arg;

Eigen::Map<const RowsD> rows3(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw std::invalid_argument(std::string(name) + ": expected an (N, 3) array, got " + io::describe(a));
  }
  return Eigen::Map<const RowsD>(a.data(), a.shape(0), 3);
}

std::vector<std::int64_t> indices_arg(const py::object& obj, const char* name) {
  const auto a = io::real_array<std::int64_t>(array_arg(obj, name), name);
  if (a.ndim() != 1) throw std::invalid_argument(std::string(name) + ": expected an (N,) array of indices, got " + io::describe(a));
  return std::vector<std::int64_t>(a.data(), a.data() + a.size());
}

// A part as the detector holds it: (indices, layer, yaw90, origin (2), extents (2), long_u1, m,
// n, cut (4)), the fields split_footprint returns (less ambiguous and the cost).
// t[k] cast to T, or an error naming the field.
template <typename T>
T field_of(const py::sequence& t, std::size_t k, const std::string& name, const char* field, const char* expected) {
  try {
    return t[k].cast<T>();
  } catch (const py::cast_error&) {
    throw std::invalid_argument(name + "." + field + ": expected " + expected + ", got " +
                                std::string(py::str(py::type::of(t[k]).attr("__name__"))));
  }
}

FootprintPart part_arg(const py::handle& obj, std::size_t k) {
  const std::string name = "parts[" + std::to_string(k) + "]";
  if (!py::isinstance<py::sequence>(obj) || py::len(obj) != 9) {
    throw std::invalid_argument(name + ": expected (indices, layer, yaw90, origin, extents, long_u1, m, n, cut)");
  }
  const auto t = py::reinterpret_borrow<py::sequence>(obj);
  FootprintPart p;
  p.indices = indices_arg(py::reinterpret_borrow<py::object>(t[0]), (name + ".indices").c_str());
  p.layer = field_of<int>(t, 1, name, "layer", "an integer");
  p.yaw90 = field_of<double>(t, 2, name, "yaw90", "a number (rad)");
  const auto o = field_of<std::array<double, 2>>(t, 3, name, "origin", "2 numbers (m)");
  const auto e = field_of<std::array<double, 2>>(t, 4, name, "extents", "2 numbers (m)");
  p.origin = Eigen::Vector2d(o[0], o[1]);
  p.extent = Eigen::Vector2d(e[0], e[1]);
  p.long_u1 = field_of<bool>(t, 5, name, "long_u1", "a bool");
  p.m = field_of<int>(t, 6, name, "m", "an integer");
  p.n = field_of<int>(t, 7, name, "n", "an integer");
  p.cut = field_of<std::array<bool, 4>>(t, 8, name, "cut", "4 bools");
  const bool finite = std::isfinite(p.yaw90) && p.origin.allFinite() && p.extent.allFinite() &&
                      p.origin.cwiseAbs().maxCoeff() <= kMaxCoordinate && p.extent.minCoeff() >= 0.0 &&
                      p.extent.maxCoeff() <= kMaxCoordinate;
  if (p.m < 1 || p.n < 1 || static_cast<long long>(p.m) * p.n > kMaxTiles || p.layer < 0 || p.layer > 1000 || !finite) {
    throw std::invalid_argument(name + ": expected 1 <= m n <= " + std::to_string(kMaxTiles) +
                                ", a layer in [0, 1000], yaw90 finite, origin within " + std::to_string(kMaxCoordinate) +
                                " m and extents in [0, " + std::to_string(kMaxCoordinate) + "] m");
  }
  return p;
}

// Every coordinate finite and within kMaxCoordinate, or an error naming the argument.
template <typename T>
void check_points(const T* p, std::size_t count, const char* name) {
  for (std::size_t k = 0; k < count; ++k) {
    if (!std::isfinite(p[k]) || std::abs(p[k]) > kMaxCoordinate) {
      throw std::invalid_argument(std::string(name) + ": expected finite coordinates within " + std::to_string(kMaxCoordinate) +
                                  " m, got " + std::to_string(p[k]) + " at row " + std::to_string(k / 3));
    }
  }
}
}  // namespace

void define_multi(py::module_& m) {
  m.def(
      "silhouette",
      [](const CameraIntrinsics& camera, const Brick& brick, const py::handle& T_camera_brick) {
        const Eigen::Isometry3d T = io::transform_from(T_camera_brick, "T_camera_brick");
        const Silhouette s = box_silhouette(camera, 0.5 * Eigen::Vector3d(brick.length, brick.width, brick.height), T);
        return py::make_tuple(s.area, s.in_image);
      },
      py::arg("camera"), py::arg("brick"), py::arg("T_camera_brick"),
      "The brick's projected area in pixels (the convex hull of its corners) and the share of it inside the "
      "image; (0, 0) when a corner is within 5 cm of the camera's plane or behind it.");
  m.def(
      "thin_by_area",
      [](const py::object& z, std::size_t count) {
        const auto a = io::real_array<float>(array_arg(z, "z"), "z");
        if (a.ndim() != 1) throw std::invalid_argument("z: expected an (N,) array of depths, got " + io::describe(a));
        std::vector<std::int64_t> keep;
        std::vector<double> weight;
        thin_by_area(a.data(), static_cast<std::size_t>(a.size()), count, keep, weight);
        py::array_t<std::int64_t> k(static_cast<py::ssize_t>(keep.size()));
        py::array_t<double> w(static_cast<py::ssize_t>(weight.size()));
        if (!keep.empty()) {
          std::memcpy(k.mutable_data(), keep.data(), sizeof(std::int64_t) * keep.size());
          std::memcpy(w.mutable_data(), weight.data(), sizeof(double) * weight.size());
        }
        return py::make_tuple(k, w);
      },
      py::arg("z"), py::arg("count"),
      "About `count` of a component's samples, each kept in proportion to the area it stands for (z^2), and "
      "how many samples each stands for (step / z^2, at least 1): (indices, weights).");
  m.def("brick_count", &brick_count, py::arg("extent"), py::arg("size"), py::arg("cut") = false,
        "Bricks of `size` along a side `extent` long: the nearest whole number; along a side cut by the image's "
        "border, every brick it shows more than 0.15 of.");
  m.def(
      "split_footprint",
      [](const py::object& points_world, const py::object& normals_world, const Brick& brick, double eroded,
         double gap, const py::object& at_border, const py::object& eye_world, double row_step, bool cut_steps) {
        const auto p = io::real_array<double>(array_arg(points_world, "points_world"), "points_world");
        const auto nrm = io::real_array<double>(array_arg(normals_world, "normals_world"), "normals_world");
        const auto P = rows3(p, "points_world");
        const auto N = rows3(nrm, "normals_world");
        std::vector<std::uint8_t> border;
        if (!at_border.is_none()) {
          const auto b = io::real_array<double>(array_arg(at_border, "at_border"), "at_border");
          if (b.ndim() != 1) throw std::invalid_argument("at_border: expected an (N,) array of flags, got " + io::describe(b));
          border.resize(static_cast<std::size_t>(b.size()));
          for (py::ssize_t k = 0; k < b.size(); ++k) {
            if (!std::isfinite(b.data()[k])) throw std::invalid_argument("at_border: expected flags (0 or not), got a NaN");
            border[static_cast<std::size_t>(k)] = b.data()[k] != 0.0;
          }
        }
        FootprintConfig config;
        config.eroded = eroded;
        config.gap = gap;
        config.cut_steps = cut_steps;
        if (!eye_world.is_none()) {
          const auto e = io::real_array<double>(array_arg(eye_world, "eye_world"), "eye_world");
          if (e.ndim() != 1 || e.size() != 3) {
            throw std::invalid_argument("eye_world: expected 3 coordinates, got " + io::describe(e));
          }
          config.eye = Eigen::Vector3d(e.data()[0], e.data()[1], e.data()[2]);
          config.row_step = row_step;
        }
        std::vector<FootprintPart> parts;
        {
          py::gil_scoped_release release;
          parts = split_footprint(P, N, brick, border, config);
        }
        py::list out;
        for (const auto& part : parts) {
          py::array_t<std::int64_t> idx(static_cast<py::ssize_t>(part.indices.size()));
          if (!part.indices.empty()) std::memcpy(idx.mutable_data(), part.indices.data(), sizeof(std::int64_t) * part.indices.size());
          out.append(py::make_tuple(idx, part.layer, part.yaw90, py::make_tuple(part.origin.x(), part.origin.y()),
                                    py::make_tuple(part.extent.x(), part.extent.y()), part.long_u1, part.m, part.n,
                                    part.ambiguous, part.cost_u1_less_u2,
                                    py::make_tuple(part.cut[0], part.cut[1], part.cut[2], part.cut[3])));
        }
        return out;
      },
      py::arg("points_world"), py::arg("normals_world"), py::arg("brick"), py::arg("eroded") = 0.0,
      py::arg("gap") = 0.02, py::arg("at_border") = py::none(), py::arg("eye_world") = py::none(),
      py::arg("row_step") = 0.0, py::arg("cut_steps") = true,
      "One colour's points (world frame, z up) split by layer, by gaps on the ground, by cuts where a part that is "
      "no rectangle steps (cut_steps) and by the brick's footprint (docs/multi_tracking.md): per part (indices, "
      "layer, yaw90, origin (2), extents (2), long_u1, m, n, ambiguous, cost_u1_less_u2, cut (4)). row_step is used "
      "only with eye_world.");

  py::class_<PartFitConfig>(m, "PartFitConfig", "The parts' fits' settings (part_fit.hpp; MultiConfig's)")
      .def(py::init<>())
      .def_readwrite("step", &PartFitConfig::step)
      .def_readwrite("min_points", &PartFitConfig::min_points)
      .def_readwrite("max_fit_points", &PartFitConfig::max_fit_points)
      .def_readwrite("min_inlier_ratio", &PartFitConfig::min_inlier_ratio)
      .def_readwrite("max_position_sigma", &PartFitConfig::max_position_sigma)
      .def_readwrite("max_yaw_sigma", &PartFitConfig::max_yaw_sigma)
      .def_readwrite("refine", &PartFitConfig::refine)
      .def("__repr__", [](const py::object& self) { return io::repr_properties(self); });
  m.def(
      "fit_parts",
      [](const py::object& points_camera, const py::object& weights, double scale, const py::object& inner,
         const py::object& points_world, const py::object& normals_world, const py::sequence& parts, const Brick& brick,
         const CameraIntrinsics& camera, const py::handle& T_world_camera, const PartFitConfig& config) {
        const auto pc = io::real_array<float>(array_arg(points_camera, "points_camera"), "points_camera");
        if (pc.ndim() != 2 || pc.shape(1) != 3) {
          throw std::invalid_argument("points_camera: expected an (N, 3) array, got " + io::describe(pc));
        }
        const auto w = io::real_array<double>(array_arg(weights, "weights"), "weights");
        check_points(pc.data(), static_cast<std::size_t>(pc.size()), "points_camera");
        if (w.ndim() != 1 || w.size() != pc.shape(0)) {
          throw std::invalid_argument("weights: expected one per point (" + std::to_string(pc.shape(0)) + "), got " +
                                      io::describe(w));
        }
        if (!std::isfinite(scale) || scale <= 0.0) throw std::invalid_argument("scale: expected a positive number, got " + std::to_string(scale));
        ColourPoints pts;
        pts.points_camera = pc.data();
        pts.count = static_cast<std::size_t>(pc.shape(0));
        pts.weights = w.data();
        pts.scale = scale;
        pts.inner = indices_arg(inner, "inner");
        const auto pw = io::real_array<double>(array_arg(points_world, "points_world"), "points_world");
        const auto nw = io::real_array<double>(array_arg(normals_world, "normals_world"), "normals_world");
        pts.world = rows3(pw, "points_world");
        pts.normals = rows3(nw, "normals_world");
        check_points(pw.data(), static_cast<std::size_t>(pw.size()), "points_world");
        check_points(nw.data(), static_cast<std::size_t>(nw.size()), "normals_world");
        const Eigen::Isometry3d T = io::transform_from(T_world_camera, "T_world_camera");
        brick.validate();
        camera.validate();
        config.validate();
        struct Job {
          FootprintPart part;
          std::optional<bool> long_u1;
          bool covered;
        };
        std::vector<Job> jobs;
        for (std::size_t k = 0; k < parts.size(); ++k) {
          const py::object job = parts[k];
          if (!py::isinstance<py::sequence>(job) || py::len(job) != 3) {
            throw std::invalid_argument("parts[" + std::to_string(k) + "]: expected (part, long_u1 or None, covered)");
          }
          const auto t = py::reinterpret_borrow<py::sequence>(job);
          const std::string name = "parts[" + std::to_string(k) + "]";
          jobs.push_back({part_arg(t[0], k),
                          t[1].is_none() ? std::nullopt : std::optional<bool>(field_of<bool>(t, 1, name, "long_u1", "a bool or None")),
                          field_of<bool>(t, 2, name, "covered", "a bool")});
        }
        std::vector<std::vector<PartDetection>> found(jobs.size());
        {
          py::gil_scoped_release release;
          for (std::size_t k = 0; k < jobs.size(); ++k) {
            found[k] = fit_part(jobs[k].part, pts, brick, camera, T, jobs[k].long_u1, jobs[k].covered, config);
          }
        }
        py::list out;
        for (const auto& ds : found) {
          py::list row;
          for (const auto& d : ds) {
            row.append(py::make_tuple(io::to_numpy(d.T_world_brick), io::to_numpy(d.T_camera_brick), io::to_numpy(d.covariance),
                                      d.points, d.visible_fraction, d.in_image_fraction, d.inlier_ratio, d.constrained));
          }
          out.append(row);
        }
        return out;
      },
      py::arg("points_camera"), py::arg("weights"), py::arg("scale"), py::arg("inner"), py::arg("points_world"),
      py::arg("normals_world"), py::arg("parts"), py::arg("brick"), py::arg("camera"), py::arg("T_world_camera"),
      py::arg("config"),
      "Each part of one colour's points fitted as bricks (part_fit.hpp, docs/multi_tracking.md). points_camera (N, 3) "
      "and weights (N,): every sample kept and the grid samples each stands for; scale: every sample's weight over the "
      "interior ones'; inner (M,): the interior samples; points_world, normals_world (M, 3): theirs in the world; "
      "parts: (part, long_u1 or None, covered), part the fields (indices into inner, layer, yaw90, origin, extents, "
      "long_u1, m, n, cut). Per part a list of (T_world_brick, T_camera_brick, covariance (6, 6), points, "
      "visible_fraction, in_image_fraction, inlier_ratio, constrained).");
  m.def(
      "face_support",
      [](const py::handle& T_world_box, const std::array<double, 3>& size, const py::object& points_world,
         const py::object& normals_world, const std::array<double, 3>& eye_world) {
        const Eigen::Isometry3d T = io::transform_from(T_world_box, "T_world_box");
        const auto pw = io::real_array<double>(array_arg(points_world, "points_world"), "points_world");
        const auto nw = io::real_array<double>(array_arg(normals_world, "normals_world"), "normals_world");
        const auto P = rows3(pw, "points_world");
        const auto N = rows3(nw, "normals_world");
        if (N.rows() != P.rows()) throw std::invalid_argument("normals_world: expected one per point, got " + io::describe(nw));
        std::vector<std::int64_t> rows(static_cast<std::size_t>(P.rows()));
        for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = static_cast<std::int64_t>(k);
        const auto s = face_support(T, Eigen::Vector3d(size[0], size[1], size[2]), P, N, rows,
                                    Eigen::Vector3d(eye_world[0], eye_world[1], eye_world[2]));
        return py::make_tuple(s[0], s[1]);
      },
      py::arg("T_world_box"), py::arg("size"), py::arg("points_world"), py::arg("normals_world"), py::arg("eye_world"),
      "Whether the box's vertical face that looks at the eye, along its x and along its y, was seen (part_fit.hpp).");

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
