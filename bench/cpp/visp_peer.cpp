// A peer benchmark against ViSP's model-based tracker (vpMbGenericTracker, Debian's
// libvisp-dev 3.5), on the same ray-cast RGB-D frames as brickfit::Tracker:
//
//   brickfit               brickfit::Tracker, default TrackerConfig (kf mode), initialising itself
//   visp_depth_dense       vpMbGenericTracker, DEPTH_DENSE_TRACKER
//   visp_edge_depth_dense  vpMbGenericTracker, EDGE_TRACKER | DEPTH_DENSE_TRACKER (edges on the
//                          grey image converted from the RGB frame)
//
// ViSP tracks a box model (.cao written at start) and is initialised from the TRUE pose on the
// first frame of every sequence (initFromPose): an advantage brickfit does not get. It is never
// given the truth again; frames where track() throws or returns a non-finite pose are invalid.
//
//   brickfit_visp_peer [--out PATH] [--quick] [--verbose] [--me-mu X]
//
// --verbose prints ViSP's outcome per frame on stderr; --me-mu sets the moving edges' contrast
// tolerances mu1 = mu2 (ViSP's examples: 0.5), for a sensitivity run.
//
// Built with -DBRICKFIT_BUILD_BENCHMARKS=ON -DBRICKFIT_BUILD_VISP_PEER=ON.
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpConfig.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpMath.h>
#include <visp3/core/vpPolygon3D.h>
#include <visp3/mbt/vpMbGenericTracker.h>
#include <visp3/me/vpMe.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "brickfit/testing/synthetic.hpp"
#include "brickfit/tracker.hpp"

#ifndef BRICKFIT_VERSION
#define BRICKFIT_VERSION "unknown"
#endif

namespace {

using brickfit::Brick;
using brickfit::CameraIntrinsics;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = M_PI / 180.0;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------------
// The frames.

struct Sequence {
  std::string name;  // e.g. "yaw=-30"
  double yaw = 0.0;  // radians
  std::vector<brickfit::test::Frame> frames;
  std::vector<Eigen::Isometry3d> T_world_camera;
  std::vector<double> stamps;
  std::vector<double> depth_sigma;
};

constexpr double kStaticSigma = 0.002;  // metres

// (a) the thesis's detection set-up: camera 0.70 m high, brick 1 m ahead, static.
Sequence static_sequence(const Brick& brick, double yaw, int frames, unsigned seed0) {
  Sequence s;
  s.yaw = yaw;
  char name[32];
  std::snprintf(name, sizeof name, "yaw=%+.1f", yaw / kDeg);
  s.name = name;
  for (int k = 0; k < frames; ++k) {
    Eigen::Isometry3d T_wc;
    s.frames.push_back(brickfit::test::thesis_frame(brick, yaw, 1.0, kStaticSigma,
                                                    seed0 + static_cast<unsigned>(k), &T_wc));
    s.T_world_camera.push_back(T_wc);
    s.stamps.push_back(k / 30.0);
    s.depth_sigma.push_back(kStaticSigma);
  }
  return s;
}

// Depth noise growing with range, at the brick centre's depth z (camera frame).
double sway_sigma(double z) { return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4); }

// (b) the swaying approach: a camera 0.70 m high drives from x = 0 towards the brick (on the
// ground at x = 2.4 m) at 0.4 m/s until 0.9 m from it, 30 frames/s, swaying sideways,
// aimed at the brick centre, then rolled and pitched by small oscillations.
Sequence sway_sequence(const CameraIntrinsics& camera, const Brick& brick, double yaw, unsigned seed0) {
  Sequence s;
  s.yaw = yaw;
  char name[32];
  std::snprintf(name, sizeof name, "yaw=%+.0f", yaw / kDeg);
  s.name = name;
  const double brick_x = 2.4, speed = 0.4, stop_distance = 0.9, fps = 30.0;
  const Eigen::Isometry3d T_wb = brickfit::test::brick_on_ground(brick, brick_x, 0.0, yaw);
  const Eigen::Vector3d centre = T_wb.translation();
  for (int k = 0;; ++k) {
    const double t = k / fps;
    const double x = speed * t;
    if (brick_x - x < stop_distance - 1e-12) break;
    const Eigen::Vector3d eye(x, 0.08 * std::sin(2 * M_PI * 0.7 * t), 0.70);
    Eigen::Isometry3d T_wc = brickfit::test::camera_looking_at(eye, centre);
    const double roll = 2.5 * kDeg * 0.5 * (std::sin(2 * M_PI * 0.9 * t) + std::sin(2 * M_PI * 2.3 * t));
    const double pitch = 2.5 * kDeg * 0.5 * (std::sin(2 * M_PI * 0.6 * t) + std::sin(2 * M_PI * 1.7 * t));
    T_wc.linear() = T_wc.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const double z = (T_wc.inverse() * T_wb).translation().z();
    const double sigma = sway_sigma(z);
    s.frames.push_back(brickfit::test::render(camera, brick, T_wc, T_wb, sigma, seed0 + static_cast<unsigned>(k)));
    s.T_world_camera.push_back(T_wc);
    s.stamps.push_back(t);
    s.depth_sigma.push_back(sigma);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Errors.

struct FrameResult {
  bool valid = false;
  double ms = kNaN;        // the update (brickfit) or track() alone (ViSP)
  double cloud_ms = 0.0;   // ViSP: building the point cloud from the depth image
  double grey_ms = 0.0;    // ViSP edges: the grey image from the RGB frame
  double centre_err = kNaN;  // metres
  double rot_err = kNaN;     // radians, modulo the half turn about the brick's z
  double x_err = kNaN;       // metres, along the brick's own x axis (signed)
  double visp_error_rms = kNaN;  // ViSP: RMS of getError() (the stacked residual vector)
  double proj_err_deg = kNaN;    // ViSP: computeCurrentProjectionError at the returned pose
  int visp_features_depth = 0, visp_features_edge = 0;
  std::string failure;  // why invalid
};

double rotation_angle(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

void score(const Eigen::Isometry3d& T_true, const Eigen::Isometry3d& T_est, FrameResult& r) {
  r.centre_err = (T_est.translation() - T_true.translation()).norm();
  const Eigen::Matrix3d R_true = T_true.linear();
  const Eigen::Matrix3d R_flip = R_true * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const Eigen::Matrix3d R_est = T_est.linear();
  r.rot_err = std::min(rotation_angle(R_true.transpose() * R_est), rotation_angle(R_flip.transpose() * R_est));
  r.x_err = (T_true.inverse() * T_est).translation().x();
}

// ---------------------------------------------------------------------------------------------
// The methods.

std::vector<FrameResult> run_brickfit(const CameraIntrinsics& camera, const Brick& brick, const Sequence& seq) {
  brickfit::Tracker tracker(camera, brick, brickfit::TrackerConfig{});
  std::vector<FrameResult> out;
  for (size_t k = 0; k < seq.frames.size(); ++k) {
    const auto& f = seq.frames[k];
    FrameResult r;
    const auto t0 = Clock::now();
    const brickfit::Estimate est = tracker.update(f.rgb, f.depth, &seq.T_world_camera[k], seq.stamps[k]);
    r.ms = ms_since(t0);
    r.valid = est.valid;
    if (est.valid) {
      score(f.T_camera_brick, est.T_camera_brick, r);
    } else {
      r.failure = brickfit::status_name(est.status);
    }
    out.push_back(r);
  }
  return out;
}

// ViSP's settings, written to the JSON as they are used.
struct VispSettings {
  unsigned depth_dense_step = 2;        // pixels, both directions (ViSP's own default)
  double angle_appear_deg = 80.0;       // the RGB-D tutorial's depth config (cube_depth.xml)
  double angle_disappear_deg = 85.0;
  double near_clipping = 0.1;           // metres
  double far_clipping = 5.0;
  unsigned clipping_flags = vpPolygon3D::NEAR_CLIPPING | vpPolygon3D::FAR_CLIPPING | vpPolygon3D::FOV_CLIPPING;
  // Moving edges: ViSP's testGenericTracker.cpp (generic-with-dataset) values.
  unsigned me_mask_size = 5;
  unsigned me_mask_number = 180;
  unsigned me_range = 8;
  double me_threshold = 10000.0;
  double me_mu1 = 0.5, me_mu2 = 0.5;
  double me_sample_step = 5.0;
  double good_moving_edges_ratio = 0.4;  // ViSP's default
};

vpHomogeneousMatrix to_visp(const Eigen::Isometry3d& T) {
  vpHomogeneousMatrix M;
  for (unsigned i = 0; i < 3; ++i) {
    for (unsigned j = 0; j < 4; ++j) M[i][j] = T.matrix()(i, j);
  }
  return M;
}

Eigen::Isometry3d from_visp(const vpHomogeneousMatrix& M) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) T.matrix()(i, j) = M[static_cast<unsigned>(i)][static_cast<unsigned>(j)];
  }
  return T;
}

bool finite_pose(const vpHomogeneousMatrix& M) {
  for (unsigned i = 0; i < 4; ++i) {
    for (unsigned j = 0; j < 4; ++j) {
      if (!std::isfinite(M[i][j])) return false;
    }
  }
  return true;
}

// The brick as a box in ViSP's .cao format, in the brick frame (origin at the centre, x the
// length, y the width, z the height). Each face's points run counter-clockwise seen from
// outside, so that the normal (Newell's, as vpMbtPolygon::isVisible computes it) points out.
// The face order is kFaceNormals' order.
const Eigen::Vector3d kFaceNormals[6] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
const char* const kFaceNames[6] = {"-z (bottom)", "+z (top)", "-y", "+y", "-x", "+x"};

std::string write_cao(const Brick& brick, const std::filesystem::path& dir) {
  const double hx = brick.length / 2, hy = brick.width / 2, hz = brick.height / 2;
  const double p[8][3] = {{-hx, -hy, -hz}, {hx, -hy, -hz}, {hx, hy, -hz}, {-hx, hy, -hz},
                          {-hx, -hy, hz},  {hx, -hy, hz},  {hx, hy, hz},  {-hx, hy, hz}};
  const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  // Check the winding against the intended outward normals before ViSP sees it.
  for (int f = 0; f < 6; ++f) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const double* c = p[faces[f][i]];
      const double* d = p[faces[f][(i + 1) % 4]];
      n.x() += (c[1] - d[1]) * (c[2] + d[2]);
      n.y() += (c[2] - d[2]) * (c[0] + d[0]);
      n.z() += (c[0] - d[0]) * (c[1] + d[1]);
    }
    if (n.normalized().dot(kFaceNormals[f]) < 0.999) throw std::logic_error("brick.cao: a face is wound inwards");
  }
  const std::filesystem::path path = dir / "brick.cao";
  std::ofstream os(path);
  os << "V1\n# brickfit's brick (" << brick.name << "), brick frame: origin at the centre, x length "
     << brick.length << " m, y width " << brick.width << " m, z height " << brick.height << " m\n";
  os << "# 3D points\n8\n";
  for (const auto& q : p) os << q[0] << " " << q[1] << " " << q[2] << "\n";
  os << "# 3D lines\n0\n# faces from lines\n0\n# faces from points (counter-clockwise seen from outside)\n6\n";
  for (int f = 0; f < 6; ++f) {
    os << "4 " << faces[f][0] << " " << faces[f][1] << " " << faces[f][2] << " " << faces[f][3] << "  # "
       << kFaceNames[f] << "\n";
  }
  os << "# cylinders\n0\n# circles\n0\n";
  if (!os) throw std::runtime_error("cannot write " + path.string());
  return path.string();
}

// The faces facing the camera at T_camera_brick by more than `margin` (cosine) and those
// facing away: what ViSP's visibility must agree with if the .cao faces point outwards.
void expected_faces(const Brick& brick, const Eigen::Isometry3d& T_cb, double margin, std::vector<int>& facing,
                    std::vector<int>& away) {
  const Eigen::Vector3d half(brick.length / 2, brick.width / 2, brick.height / 2);
  const Eigen::Vector3d cam_in_brick = T_cb.inverse().translation();
  for (int f = 0; f < 6; ++f) {
    const Eigen::Vector3d centre = kFaceNormals[f].cwiseProduct(half);
    const double c = kFaceNormals[f].dot((cam_in_brick - centre).normalized());
    if (c > margin) facing.push_back(f);
    if (c < 0.0) away.push_back(f);
  }
}

struct FaceCheck {
  bool done = false;
  bool ok = true;
  std::string text;
};

struct VispRun {
  std::vector<FrameResult> frames;
  double init_ms = kNaN;  // initFromPose on frame 0 (not in the per-frame times)
};

bool g_verbose = false;  // --verbose: ViSP's per-frame outcome on stderr

// loadModel() prints the model's counts on std::cout whatever its verbose flag: kept off the table.
struct SilenceCout {
  std::ostringstream sink;
  std::streambuf* old = std::cout.rdbuf(sink.rdbuf());
  ~SilenceCout() { std::cout.rdbuf(old); }
};

VispRun run_visp(int tracker_type, const CameraIntrinsics& camera, const Brick& brick, const std::string& cao,
                 const VispSettings& settings, const Sequence& seq, FaceCheck& face_check) {
  const bool edges = (tracker_type & vpMbGenericTracker::EDGE_TRACKER) != 0;
  vpMbGenericTracker tracker(1, tracker_type);
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(camera.fx, camera.fy, camera.cx, camera.cy);
  tracker.setCameraParameters(cam);
  tracker.setAngleAppear(vpMath::rad(settings.angle_appear_deg));
  tracker.setAngleDisappear(vpMath::rad(settings.angle_disappear_deg));
  tracker.setNearClippingDistance(settings.near_clipping);
  tracker.setFarClippingDistance(settings.far_clipping);
  tracker.setClipping(settings.clipping_flags);
  tracker.setDepthDenseSamplingStep(settings.depth_dense_step, settings.depth_dense_step);
  if (edges) {
    vpMe me;
    me.setMaskSize(settings.me_mask_size);
    me.setMaskNumber(settings.me_mask_number);
    me.setRange(settings.me_range);
    me.setThreshold(settings.me_threshold);
    me.setMu1(settings.me_mu1);
    me.setMu2(settings.me_mu2);
    me.setSampleStep(settings.me_sample_step);
    tracker.setMovingEdge(me);
    tracker.setGoodMovingEdgesRatioThreshold(settings.good_moving_edges_ratio);
  }
  {
    SilenceCout quiet;
    tracker.loadModel(cao);
  }

  const unsigned W = static_cast<unsigned>(camera.width), H = static_cast<unsigned>(camera.height);
  vpImage<unsigned char> I(H, W);
  // The cloud's buffer is allocated once per sequence, outside the timed region, and refilled
  // every frame (as ViSP's own grabbers refill theirs).
  std::vector<vpColVector> cloud(static_cast<size_t>(W) * H, vpColVector(3));
  const std::string name = "Camera";  // the single camera's name in vpMbGenericTracker(1, type)
  VispRun run;
  bool lost_model = false;
  cv::Mat grey;
  for (size_t k = 0; k < seq.frames.size(); ++k) {
    const auto& f = seq.frames[k];
    FrameResult r;
    // The grey image (used by the edges; for depth alone only as the image size and for the
    // projection-error diagnostic, so not counted there).
    auto t0 = Clock::now();
    cv::cvtColor(f.rgb, grey, cv::COLOR_RGB2GRAY);
    for (unsigned v = 0; v < H; ++v) std::memcpy(I[v], grey.ptr<unsigned char>(static_cast<int>(v)), W);
    if (edges) r.grey_ms = ms_since(t0);
    // The point cloud: width*height points, back-projected, NaN where no depth.
    t0 = Clock::now();
    for (unsigned v = 0; v < H; ++v) {
      const float* d = f.depth.ptr<float>(static_cast<int>(v));
      for (unsigned u = 0; u < W; ++u) {
        vpColVector& p = cloud[static_cast<size_t>(v) * W + u];
        const double z = d[u];
        if (std::isfinite(z) && z > 0.0) {
          p[0] = (u - camera.cx) * z / camera.fx;
          p[1] = (v - camera.cy) * z / camera.fy;
          p[2] = z;
        } else {
          p[0] = p[1] = p[2] = kNaN;
        }
      }
    }
    r.cloud_ms = ms_since(t0);

    if (k == 0) {
      // The advantage given to ViSP: its first pose is the truth.
      const auto ti = Clock::now();
      tracker.initFromPose(I, to_visp(f.T_camera_brick));
      run.init_ms = ms_since(ti);
      if (!face_check.done) {
        face_check.done = true;
        std::vector<int> facing, away;
        expected_faces(brick, f.T_camera_brick, std::cos(vpMath::rad(settings.angle_appear_deg - 5.0)), facing, away);
        vpMbHiddenFaces<vpMbtPolygon>& faces = tracker.getFaces();
        std::ostringstream os;
        os << "ViSP sees " << faces.getNbVisiblePolygon() << " of " << faces.size() << " faces:";
        for (unsigned i = 0; i < faces.size(); ++i) {
          if (faces.isVisible(i)) os << " [" << kFaceNames[i] << "]";
        }
        for (int i : facing) face_check.ok &= i < static_cast<int>(faces.size()) && faces.isVisible(static_cast<unsigned>(i));
        for (int i : away) face_check.ok &= i < static_cast<int>(faces.size()) && !faces.isVisible(static_cast<unsigned>(i));
        os << "; facing the camera (expected visible):";
        for (int i : facing) os << " [" << kFaceNames[i] << "]";
        os << (face_check.ok ? " -> orientation ok" : " -> MISMATCH: faces wound the wrong way?");
        face_check.text = os.str();
      }
    }

    std::map<std::string, const vpImage<unsigned char>*> images{{name, &I}};
    std::map<std::string, const std::vector<vpColVector>*> clouds{{name, &cloud}};
    std::map<std::string, unsigned int> widths{{name, W}}, heights{{name, H}};
    t0 = Clock::now();
    try {
      tracker.track(images, clouds, widths, heights);
      r.ms = ms_since(t0);
      r.valid = true;
    } catch (const vpException& e) {
      r.ms = ms_since(t0);
      r.failure = "vpException: " + e.getStringMessage();
    } catch (const std::exception& e) {
      r.ms = ms_since(t0);
      r.failure = std::string("exception: ") + e.what();
    }
    const vpHomogeneousMatrix cMo = tracker.getPose();
    if (r.valid && !finite_pose(cMo)) {
      r.valid = false;
      r.failure = "non-finite pose";
    }
    if (r.valid) {
      score(f.T_camera_brick, from_visp(cMo), r);
      const vpColVector e = tracker.getError();
      if (e.getRows() > 0) r.visp_error_rms = std::sqrt(e.sumSquare() / e.getRows());
      r.visp_features_depth = static_cast<int>(tracker.getNbFeaturesDepthDense());
      r.visp_features_edge = static_cast<int>(tracker.getNbFeaturesEdge());
      if (!lost_model) {
        try {
          r.proj_err_deg = tracker.computeCurrentProjectionError(I, cMo, cam);
        } catch (...) {
          lost_model = true;  // a diagnostic only; stop asking
        }
      }
    }
    if (g_verbose) {
      std::fprintf(stderr, "    %s %s frame %zu: %s centre %.1f mm rot %.2f deg edges %d depth %d proj %.1f deg %s\n",
                   edges ? "edge+dense" : "dense", seq.name.c_str(), k, r.valid ? "valid" : "INVALID",
                   r.centre_err * 1e3, r.rot_err / kDeg, r.visp_features_edge, r.visp_features_depth,
                   r.proj_err_deg, r.failure.c_str());
    }
    run.frames.push_back(r);
  }
  return run;
}

// ---------------------------------------------------------------------------------------------
// Summaries.

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

constexpr double kCorrectCentre = 0.02;  // metres: "valid and within 2 cm"

struct Summary {
  int frames = 0, valid = 0, correct = 0;
  double med_centre = kNaN, p95_centre = kNaN, max_centre = kNaN, med_abs_x = kNaN, med_rot = kNaN;
  double med_ms = kNaN, p95_ms = kNaN, med_cloud_ms = kNaN, med_grey_ms = kNaN, med_total_ms = kNaN;
  double med_visp_error_rms = kNaN, med_proj_err_deg = kNaN;
  double med_features_depth = kNaN, med_features_edge = kNaN;
  double med_init_ms = kNaN;
  int first_invalid = -1, first_incorrect = -1;  // per run only
  std::map<std::string, int> failures;
};

Summary summarise(const std::vector<FrameResult>& frames, bool visp, const std::vector<double>& init_ms = {}) {
  Summary s;
  std::vector<double> centre, absx, rot, ms, cloud, grey, total, err, proj, fd, fe;
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto& r = frames[k];
    ++s.frames;
    ms.push_back(r.ms);
    cloud.push_back(r.cloud_ms);
    grey.push_back(r.grey_ms);
    total.push_back(r.ms + r.cloud_ms + r.grey_ms);
    if (!r.valid) {
      ++s.failures[r.failure];
      if (s.first_invalid < 0) s.first_invalid = static_cast<int>(k);
      if (s.first_incorrect < 0) s.first_incorrect = static_cast<int>(k);
      continue;
    }
    ++s.valid;
    if (r.centre_err < kCorrectCentre) {
      ++s.correct;
    } else if (s.first_incorrect < 0) {
      s.first_incorrect = static_cast<int>(k);
    }
    centre.push_back(r.centre_err);
    absx.push_back(std::abs(r.x_err));
    rot.push_back(r.rot_err);
    err.push_back(r.visp_error_rms);
    proj.push_back(r.proj_err_deg);
    fd.push_back(r.visp_features_depth);
    fe.push_back(r.visp_features_edge);
  }
  s.med_centre = quantile(centre, 0.5);
  s.p95_centre = quantile(centre, 0.95);
  s.max_centre = quantile(centre, 1.0);
  s.med_abs_x = quantile(absx, 0.5);
  s.med_rot = quantile(rot, 0.5);
  s.med_ms = quantile(ms, 0.5);
  s.p95_ms = quantile(ms, 0.95);
  if (visp) {
    s.med_cloud_ms = quantile(cloud, 0.5);
    s.med_grey_ms = quantile(grey, 0.5);
    s.med_visp_error_rms = quantile(err, 0.5);
    s.med_proj_err_deg = quantile(proj, 0.5);
    s.med_features_depth = quantile(fd, 0.5);
    s.med_features_edge = quantile(fe, 0.5);
    s.med_init_ms = quantile(init_ms, 0.5);
  }
  s.med_total_ms = quantile(total, 0.5);
  return s;
}

const char* const kMethods[3] = {"brickfit", "visp_depth_dense", "visp_edge_depth_dense"};

struct MethodResults {
  std::vector<std::vector<FrameResult>> runs;  // per sequence
  std::vector<double> init_ms;                 // ViSP, per sequence
  std::vector<FrameResult> all() const {
    std::vector<FrameResult> a;
    for (const auto& r : runs) a.insert(a.end(), r.begin(), r.end());
    return a;
  }
};

struct Protocol {
  std::string name, description;
  std::vector<std::string> run_names;
  std::vector<int> run_frames;
  std::vector<double> run_sigma_min, run_sigma_max;
  MethodResults methods[3];
  Summary summary[3];
};

std::string fmt(double x, int prec = 1) {
  if (!std::isfinite(x)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  return b;
}

void print_table(const Protocol& p) {
  std::printf("\n== %s: %s\n", p.name.c_str(), p.description.c_str());
  std::printf("%-22s %6s %6s %6s %8s %8s %8s %8s %8s %8s %8s %8s %7s %7s\n", "method", "frames", "valid", "<2cm",
              "med mm", "p95 mm", "max mm", "|dx| mm", "rot deg", "ms/frame", "cloud ms", "grey ms", "x bf", "x bf+in");
  const double bf = p.summary[0].med_ms;
  for (int m = 0; m < 3; ++m) {
    const Summary& s = p.summary[m];
    std::printf("%-22s %6d %6d %6d %8s %8s %8s %8s %8s %8s %8s %8s %7s %7s\n", kMethods[m], s.frames, s.valid,
                s.correct, fmt(s.med_centre * 1e3).c_str(), fmt(s.p95_centre * 1e3).c_str(),
                fmt(s.max_centre * 1e3).c_str(), fmt(s.med_abs_x * 1e3).c_str(), fmt(s.med_rot / kDeg, 2).c_str(),
                fmt(s.med_ms, 2).c_str(), m ? fmt(s.med_cloud_ms, 2).c_str() : "-",
                m == 2 ? fmt(s.med_grey_ms, 2).c_str() : "-", fmt(s.med_ms / bf, 2).c_str(),
                fmt(s.med_total_ms / bf, 2).c_str());
  }
  // Per run: valid counts and median centre error, so that where ViSP loses the brick shows.
  std::printf("   per run (valid/frames, median centre error mm, first invalid frame):\n");
  for (size_t i = 0; i < p.run_names.size(); ++i) {
    std::printf("   %-10s", p.run_names[i].c_str());
    for (int m = 0; m < 3; ++m) {
      const Summary s = summarise(p.methods[m].runs[i], m > 0);
      std::printf("  %s %d/%d %s mm%s", m == 0 ? "bf" : (m == 1 ? "dd" : "ed"), s.valid, s.frames,
                  fmt(s.med_centre * 1e3).c_str(),
                  s.first_invalid >= 0 ? (" (1st invalid " + std::to_string(s.first_invalid) + ")").c_str() : "");
    }
    std::printf("\n");
  }
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------
// JSON.

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

std::string json_num(double x) {
  if (!std::isfinite(x)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

void json_summary(std::ostream& os, const Summary& s, bool visp, double bf_ms, const std::string& ind) {
  os << "{\n";
  os << ind << "  \"frames\": " << s.frames << ",\n";
  os << ind << "  \"valid\": " << s.valid << ",\n";
  os << ind << "  \"valid_within_2cm\": " << s.correct << ",\n";
  os << ind << "  \"median_centre_error_m\": " << json_num(s.med_centre) << ",\n";
  os << ind << "  \"p95_centre_error_m\": " << json_num(s.p95_centre) << ",\n";
  os << ind << "  \"max_centre_error_m\": " << json_num(s.max_centre) << ",\n";
  os << ind << "  \"median_abs_error_along_brick_x_m\": " << json_num(s.med_abs_x) << ",\n";
  os << ind << "  \"median_rotation_error_rad\": " << json_num(s.med_rot) << ",\n";
  os << ind << "  \"median_ms\": " << json_num(s.med_ms) << ",\n";
  os << ind << "  \"p95_ms\": " << json_num(s.p95_ms) << ",\n";
  if (visp) {
    os << ind << "  \"median_cloud_ms\": " << json_num(s.med_cloud_ms) << ",\n";
    os << ind << "  \"median_grey_ms\": " << json_num(s.med_grey_ms) << ",\n";
    os << ind << "  \"median_init_from_pose_ms\": " << json_num(s.med_init_ms) << ",\n";
    os << ind << "  \"median_visp_error_rms\": " << json_num(s.med_visp_error_rms) << ",\n";
    os << ind << "  \"median_projection_error_deg\": " << json_num(s.med_proj_err_deg) << ",\n";
    os << ind << "  \"median_features_depth_dense\": " << json_num(s.med_features_depth) << ",\n";
    os << ind << "  \"median_features_edge\": " << json_num(s.med_features_edge) << ",\n";
  }
  os << ind << "  \"median_ms_with_input\": " << json_num(s.med_total_ms) << ",\n";
  os << ind << "  \"ratio_to_brickfit\": " << json_num(s.med_ms / bf_ms) << ",\n";
  os << ind << "  \"ratio_to_brickfit_with_input\": " << json_num(s.med_total_ms / bf_ms) << ",\n";
  os << ind << "  \"first_invalid_frame\": " << s.first_invalid << ",\n";
  os << ind << "  \"first_invalid_or_over_2cm_frame\": " << s.first_incorrect << ",\n";
  os << ind << "  \"failures\": {";
  bool first = true;
  for (const auto& [why, n] : s.failures) {
    os << (first ? "" : ", ") << json_str(why) << ": " << n;
    first = false;
  }
  os << "}\n" << ind << "}";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

void write_json(const std::string& path, bool quick, const VispSettings& vs, const FaceCheck& fc,
                const std::vector<Protocol>& protocols, double elapsed_s) {
  const std::filesystem::path out_path(path);
  if (out_path.has_parent_path()) std::filesystem::create_directories(out_path.parent_path());
  std::ofstream os(path);
  os << "{\n \"meta\": {\n";
  os << "  \"tool\": \"brickfit_visp_peer\",\n";
  os << "  \"date\": " << json_str(utc_now()) << ",\n";
  os << "  \"quick\": " << (quick ? "true" : "false") << ",\n";
  os << "  \"brickfit\": " << json_str(BRICKFIT_VERSION) << ",\n";
  os << "  \"visp_version\": \"" << VISP_VERSION_MAJOR << "." << VISP_VERSION_MINOR << "." << VISP_VERSION_PATCH
     << "\",\n";
  os << "  \"hardware_threads\": " << std::thread::hardware_concurrency() << ",\n";
  os << "  \"OMP_NUM_THREADS\": " << json_str(env_or("OMP_NUM_THREADS", "unset")) << ",\n";
  os << "  \"OPENBLAS_NUM_THREADS\": " << json_str(env_or("OPENBLAS_NUM_THREADS", "unset")) << ",\n";
  os << "  \"elapsed_s\": " << json_num(elapsed_s) << ",\n";
  os << "  \"note\": " << json_str(
      "ViSP was initialised from the TRUE pose (initFromPose) on the first frame of every sequence, then track() "
      "on every frame including the first; brickfit gets no pose and initialises itself. ViSP is never given the "
      "truth again: frames where track() throws or returns a non-finite pose are invalid and the tracker carries on "
      "from its own state. Errors are over valid frames; valid_within_2cm counts valid frames within 2 cm of the "
      "true centre. Rotation error modulo the brick's half turn about its z axis.") << ",\n";
  os << "  \"timing\": " << json_str(
      "steady_clock wall time per frame: brickfit = Tracker::update (segmentation to filter, all included); ViSP "
      "median_ms = vpMbGenericTracker::track() alone; median_cloud_ms = building the width*height "
      "std::vector<vpColVector> point cloud from the depth image (buffer allocated once per sequence, untimed); median_grey_ms = RGB to grey "
      "vpImage (edge tracker only); *_with_input adds both. initFromPose is timed apart. The projection-error "
      "diagnostic (computeCurrentProjectionError) runs outside the timed region.") << ",\n";
  os << "  \"frames\": " << json_str(
      "brickfit::test::render ray caster, 640x480, fx=fy=525, cx=319.5, cy=239.5, red MBZIRC brick "
      "(0.30 x 0.20 x 0.20 m), Gaussian depth noise; static: thesis_frame at 1.0 m with sigma 0.002 m; sway: "
      "sigma = 0.0012 + 0.0019 (z-0.4)^2 at the brick centre's depth z in the camera frame.") << ",\n";
  os << "  \"face_orientation_check\": " << json_str(fc.text) << "\n";
  os << " },\n";
  os << " \"visp_settings\": {\n";
  os << "  \"constructor\": \"vpMbGenericTracker(1, type)\",\n";
  os << "  \"model\": \"box .cao, 8 points, 6 faces, brick frame, faces counter-clockwise seen from outside\",\n";
  os << "  \"camera\": \"initPersProjWithoutDistortion(fx, fy, cx, cy) from the brickfit intrinsics\",\n";
  os << "  \"point_cloud\": \"std::vector<vpColVector>(3) of width*height, NaN where no depth (the PCL overload of "
        "track() is not built in Debian's 3.5: VISP_HAVE_PCL undefined)\",\n";
  os << "  \"depth_dense_sampling_step\": [" << vs.depth_dense_step << ", " << vs.depth_dense_step << "],\n";
  os << "  \"depth_dense_filtering\": \"ViSP default (occupancy ratio 0.3)\",\n";
  os << "  \"angle_appear_deg\": " << vs.angle_appear_deg << ",\n";
  os << "  \"angle_disappear_deg\": " << vs.angle_disappear_deg << ",\n";
  os << "  \"near_clipping_m\": " << vs.near_clipping << ",\n";
  os << "  \"far_clipping_m\": " << vs.far_clipping << ",\n";
  os << "  \"clipping\": \"NEAR | FAR | FOV\",\n";
  os << "  \"moving_edges\": {\"mask_size\": " << vs.me_mask_size << ", \"mask_number\": " << vs.me_mask_number
     << ", \"range\": " << vs.me_range << ", \"threshold\": " << vs.me_threshold << ", \"mu1\": " << vs.me_mu1
     << ", \"mu2\": " << vs.me_mu2 << ", \"sample_step\": " << vs.me_sample_step
     << ", \"source\": " << json_str(vs.me_mu1 == 0.5 && vs.me_mu2 == 0.5
                                          ? "ViSP 3.5 testGenericTracker.cpp"
                                          : "ViSP 3.5 testGenericTracker.cpp, except mu1/mu2 (--me-mu)")
     << "},\n";
  os << "  \"good_moving_edges_ratio_threshold\": " << vs.good_moving_edges_ratio << ",\n";
  os << "  \"optimisation\": \"ViSP defaults: Gauss-Newton, lambda 1, 30 iterations, feature factors 1, no scan-line "
        "or Ogre visibility\"\n";
  os << " },\n";
  os << " \"protocols\": {\n";
  for (size_t pi = 0; pi < protocols.size(); ++pi) {
    const Protocol& p = protocols[pi];
    os << "  " << json_str(p.name) << ": {\n";
    os << "   \"description\": " << json_str(p.description) << ",\n";
    os << "   \"runs\": [";
    for (size_t i = 0; i < p.run_names.size(); ++i) {
      os << (i ? ", " : "") << "{\"name\": " << json_str(p.run_names[i]) << ", \"frames\": " << p.run_frames[i]
         << ", \"depth_sigma_m\": [" << json_num(p.run_sigma_min[i]) << ", " << json_num(p.run_sigma_max[i]) << "]}";
    }
    os << "],\n";
    os << "   \"methods\": {\n";
    const double bf = p.summary[0].med_ms;
    for (int m = 0; m < 3; ++m) {
      os << "    " << json_str(kMethods[m]) << ": {\n     \"summary\": ";
      json_summary(os, p.summary[m], m > 0, bf, "     ");
      os << ",\n     \"per_run\": {\n";
      for (size_t i = 0; i < p.run_names.size(); ++i) {
        const std::vector<double> init =
            m > 0 ? std::vector<double>{p.methods[m].init_ms[i]} : std::vector<double>{};
        const Summary s = summarise(p.methods[m].runs[i], m > 0, init);
        os << "      " << json_str(p.run_names[i]) << ": ";
        json_summary(os, s, m > 0, quantile([&] {
                       std::vector<double> v;
                       for (const auto& r : p.methods[0].runs[i]) v.push_back(r.ms);
                       return v;
                     }(), 0.5), "      ");
        os << (i + 1 < p.run_names.size() ? ",\n" : "\n");
      }
      os << "     }\n    }" << (m < 2 ? ",\n" : "\n");
    }
    os << "   }\n  }" << (pi + 1 < protocols.size() ? ",\n" : "\n");
  }
  os << " }\n}\n";
  if (!os) throw std::runtime_error("cannot write " + path);
}

// Renders one sequence at a time (make_sequence(i), i < n) and runs the three methods on it.
template <class MakeSequence>
void run_protocol(Protocol& p, size_t n, MakeSequence make_sequence, const CameraIntrinsics& camera,
                  const Brick& brick, const std::string& cao, const VispSettings& vs, FaceCheck& fc) {
  for (size_t i = 0; i < n; ++i) {
    const Sequence s = make_sequence(i);
    p.run_names.push_back(s.name);
    p.run_frames.push_back(static_cast<int>(s.frames.size()));
    p.run_sigma_min.push_back(*std::min_element(s.depth_sigma.begin(), s.depth_sigma.end()));
    p.run_sigma_max.push_back(*std::max_element(s.depth_sigma.begin(), s.depth_sigma.end()));
    p.methods[0].runs.push_back(run_brickfit(camera, brick, s));
    VispRun dd = run_visp(vpMbGenericTracker::DEPTH_DENSE_TRACKER, camera, brick, cao, vs, s, fc);
    p.methods[1].runs.push_back(dd.frames);
    p.methods[1].init_ms.push_back(dd.init_ms);
    VispRun ed = run_visp(vpMbGenericTracker::EDGE_TRACKER | vpMbGenericTracker::DEPTH_DENSE_TRACKER, camera, brick,
                          cao, vs, s, fc);
    p.methods[2].runs.push_back(ed.frames);
    p.methods[2].init_ms.push_back(ed.init_ms);
    std::fprintf(stderr, "  %s %s: %zu frames done\n", p.name.c_str(), s.name.c_str(), s.frames.size());
  }
  for (int m = 0; m < 3; ++m) p.summary[m] = summarise(p.methods[m].all(), m > 0, p.methods[m].init_ms);
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "bench/results/visp_peer.json";
  bool quick = false;
  VispSettings vs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      quick = true;
    } else if (a == "--verbose") {
      g_verbose = true;
    } else if (a == "--me-mu" && i + 1 < argc) {
      vs.me_mu1 = vs.me_mu2 = std::atof(argv[++i]);
      if (!(vs.me_mu1 > 0.0 && vs.me_mu1 < 1.0)) {
        std::fprintf(stderr, "--me-mu wants a value in (0, 1)\n");
        return 2;
      }
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: %s [--out PATH] [--quick] [--verbose] [--me-mu X]\n", argv[0]);
      return 0;
    } else {
      std::fprintf(stderr, "unknown argument %s (usage: %s [--out PATH] [--quick] [--verbose] [--me-mu X])\n", a.c_str(), argv[0]);
      return 2;
    }
  }
  const auto t_start = Clock::now();
  try {
    const CameraIntrinsics camera{};  // 640x480, fx = fy = 525, cx = 319.5, cy = 239.5
    const Brick brick = Brick::mbzirc("red");

    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("brickfit_visp_peer_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string cao = write_cao(brick, dir);

    std::printf("brickfit %s vs ViSP %d.%d.%d model-based tracker%s\n", BRICKFIT_VERSION, VISP_VERSION_MAJOR,
                VISP_VERSION_MINOR, VISP_VERSION_PATCH, quick ? " (--quick)" : "");
    std::printf("ViSP moving edges: mu1 = mu2 = %g%s\n", vs.me_mu1, vs.me_mu1 == 0.5 ? " (ViSP's examples)" : " (NOT ViSP's examples' 0.5)");
    std::printf("NOTE: ViSP is initialised from the TRUE pose on the first frame of every sequence (an advantage "
                "brickfit does not get); brickfit initialises itself.\n");
    std::fflush(stdout);

    FaceCheck fc;
    std::vector<Protocol> protocols(2);

    // (a) static
    {
      Protocol& p = protocols[0];
      p.name = "static";
      const int n_yaw = quick ? 3 : 25, n_frames = quick ? 2 : 10;
      p.description = "thesis set-up (camera 0.70 m high, brick 1.0 m ahead), " + std::to_string(n_yaw) +
                      " yaws from -90 to 90 deg, " + std::to_string(n_frames) +
                      " frames each, depth sigma 0.002 m, fresh tracker per yaw";
      const auto make = [&](size_t i) {
        const double yaw = (-90.0 + 180.0 * static_cast<double>(i) / (n_yaw - 1)) * kDeg;
        return static_sequence(brick, yaw, n_frames, 100u * static_cast<unsigned>(i));
      };
      run_protocol(p, static_cast<size_t>(n_yaw), make, camera, brick, cao, vs, fc);
      std::printf("face orientation check: %s\n", fc.text.c_str());
      if (!fc.ok) throw std::runtime_error("ViSP's face visibility disagrees with the model's outward normals");
      print_table(p);
    }
    // (b) sway
    {
      Protocol& p = protocols[1];
      p.name = "sway";
      const std::vector<double> yaws = quick ? std::vector<double>{0, 90} : std::vector<double>{-90, -60, -30, 0, 30, 60, 90};
      p.description =
          "camera 0.70 m high approaching the brick (x = 2.4 m) from x = 0 at 0.4 m/s to 0.9 m, 30 fps, swaying "
          "y = 0.08 sin(2 pi 0.7 t), aimed at the brick, rolled/pitched 2.5 deg oscillations; depth sigma "
          "0.0012 + 0.0019 (z-0.4)^2; fresh tracker per yaw";
      const auto make = [&](size_t i) {
        return sway_sequence(camera, brick, yaws[i] * kDeg, 10000u + 1000u * static_cast<unsigned>(i));
      };
      run_protocol(p, yaws.size(), make, camera, brick, cao, vs, fc);
      print_table(p);
    }

    const double elapsed = std::chrono::duration<double>(Clock::now() - t_start).count();
    write_json(out, quick, vs, fc, protocols, elapsed);
    std::filesystem::remove_all(dir);
    std::printf("\ncolumns: <2cm = valid and within 2 cm; errors over valid frames; |dx| = median |error along the "
                "brick's x|; ms/frame = median update (brickfit) or track() alone (ViSP); x bf = ratio to brickfit's "
                "median; x bf+in = with ViSP's cloud and grey building added\n");
    std::printf("wrote %s (%.1f s)\n", out.c_str(), elapsed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brickfit_visp_peer: %s\n", e.what());
    return 1;
  }
  return 0;
}
