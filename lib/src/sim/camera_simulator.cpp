#include "radcal/sim/camera_simulator.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <optional>

#include "radcal/camera/camera_model.hpp"
#include "radcal/core/result.hpp"
#include "radcal/fiducial/pnp_solver.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::sim {
namespace {

StampedPose ToStampedPose(Timestamp stamp, const geometry::SE3<double>& T_wc) {
  StampedPose pose;
  pose.stamp = stamp;
  pose.q_world_body = geometry::QuaternionFromRotationMatrix<double>(T_wc.R);
  pose.p_world_body = T_wc.t;
  return pose;
}

/// Board pose in the scene: centred on the optical axis of the camera's rest pose, facing it, its
/// axes parallel to the camera's (board x = image right, board y = image down).
geometry::SE3<double> PlaceBoard(const CheckerboardOptions& board, const SensorRig& rig) {
  const geometry::SE3<double> T_sc_rest = rig.trajectory().RestPose() * SensorRig::BodyFromCamera();
  const double s = board.square_size_m;
  const Eigen::Vector3d center_board(0.5 * (board.squares_x - 2) * s,
                                     0.5 * (board.squares_y - 2) * s, 0.0);
  geometry::SE3<double> T_s_board;
  T_s_board.R = T_sc_rest.R;
  T_s_board.t =
      T_sc_rest * Eigen::Vector3d(0.0, 0.0, board.distance_m) - T_s_board.R * center_board;
  return T_s_board;
}

/// Tracker of the board with the product's PnP (fiducial::PnpSolver, what `radcal camera-poses`
/// runs on a chessboard), so that the accuracy the simulation reports is that of the code users
/// run, covariance included: the solver estimates the pixel noise from its own residuals, as it
/// must on real images.
class CheckerboardTracker {
 public:
  CheckerboardTracker(const CameraSimulatorOptions& options, double scale)
      : options_(options),
        corners_m_(CheckerboardCorners(options.board, options.board.square_size_m)),
        told_corners_(CheckerboardCorners(options.board, options.board.square_size_m / scale)),
        pnp_(Camera(options.intrinsics), PnpOptionsFor(options.board)) {
    const double s = options.board.square_size_m;
    const double x0 = -s;
    const double x1 = (options.board.squares_x - 1) * s;
    const double y0 = -s;
    const double y1 = (options.board.squares_y - 1) * s;
    outline_m_ = {Eigen::Vector3d(x0, y0, 0.0), Eigen::Vector3d(x1, y0, 0.0),
                  Eigen::Vector3d(x1, y1, 0.0), Eigen::Vector3d(x0, y1, 0.0)};
  }

  struct TrackedPose {
    geometry::SE3<double> T_board_c;
    Eigen::Matrix<double, 6, 6> covariance;  // StampedPose convention, world = board
  };

  /// T_board_c in told units with its covariance, or nothing if the board is not fully visible or
  /// PnP fails.
  std::optional<TrackedPose> Track(const geometry::SE3<double>& T_c_board, Random& rng) const {
    for (const Eigen::Vector3d& corner : outline_m_) {
      if (!InsideImage(T_c_board * corner)) return std::nullopt;
    }
    std::vector<Eigen::Vector2d> pixels;
    pixels.reserve(corners_m_.size());
    const double sigma = options_.board.corner_sigma_px;
    for (const Eigen::Vector3d& corner : corners_m_) {
      const Eigen::Vector2d uv = Project(T_c_board * corner);
      const double du = rng.Gaussian(sigma);
      const double dv = rng.Gaussian(sigma);
      pixels.emplace_back(uv.x() + du, uv.y() + dv);
    }
    // FiducialPose's covariance layout (left perturbation of R_wc in w, then t_wc in w) is the
    // StampedPose convention, with the board as w.
    const fiducial::FiducialPose pose = pnp_.Solve(told_corners_, pixels);
    if (!pose.ok()) return std::nullopt;
    return TrackedPose{pose.T_wc, pose.covariance};
  }

 private:
  static camera::CameraModel Camera(const PinholeIntrinsics& k) {
    camera::CameraModel camera;
    camera.width_px = k.width_px;
    camera.height_px = k.height_px;
    camera.fx_px = k.fx_px;
    camera.fy_px = k.fy_px;
    camera.cx_px = k.cx_px;
    camera.cy_px = k.cy_px;
    return camera;
  }

  // The product's gate on the reprojection RMS (1 px) suits real corner detectors; the simulator
  // may be asked for noisier corners. The RMS over the corners is about sqrt(2) sigma, so a gate of
  // 5 sigma refuses only a failed fit, never the noise the simulation asked for.
  static fiducial::PnpOptions PnpOptionsFor(const CheckerboardOptions& board) {
    fiducial::PnpOptions options;
    options.max_reprojection_rms_px =
        std::max(options.max_reprojection_rms_px, 5.0 * board.corner_sigma_px);
    return options;
  }

  Eigen::Vector2d Project(const Eigen::Vector3d& p_c) const {
    const PinholeIntrinsics& k = options_.intrinsics;
    return {k.fx_px * p_c.x() / p_c.z() + k.cx_px, k.fy_px * p_c.y() / p_c.z() + k.cy_px};
  }

  bool InsideImage(const Eigen::Vector3d& p_c) const {
    if (p_c.z() < 0.05) return false;
    const Eigen::Vector2d uv = Project(p_c);
    const double m = options_.board.min_margin_px;
    const PinholeIntrinsics& k = options_.intrinsics;
    return uv.x() >= m && uv.y() >= m && uv.x() <= k.width_px - 1 - m &&
           uv.y() <= k.height_px - 1 - m;
  }

  const CameraSimulatorOptions& options_;
  std::vector<Eigen::Vector3d> corners_m_;
  std::vector<Eigen::Vector3d> told_corners_;
  std::array<Eigen::Vector3d, 4> outline_m_;
  fiducial::PnpSolver pnp_;
};

}  // namespace

bool CameraSimulatorOptions::IsValid(std::string* error) const {
  if (!(rate_hz > 0.0 && rate_hz <= 10000.0))
    return Fail(error, "camera.rate_hz must be in (0, 10000]");
  if (!(rotation_sigma_rad >= 0.0 && rotation_sigma_rad < 1.0)) {
    return Fail(error, "camera.rotation_sigma_rad must be in [0, 1)");
  }
  if (!(translation_sigma_m >= 0.0 && std::isfinite(translation_sigma_m))) {
    return Fail(error, "camera.translation_sigma_m must be finite and >= 0");
  }
  if (!(world_max_translation_m >= 0.0 && std::isfinite(world_max_translation_m))) {
    return Fail(error, "camera.world_max_translation_m must be finite and >= 0");
  }
  const PinholeIntrinsics& k = intrinsics;
  if (k.width_px <= 0 || k.height_px <= 0 || !(k.fx_px > 0.0) || !(k.fy_px > 0.0) ||
      !std::isfinite(k.cx_px) || !std::isfinite(k.cy_px)) {
    return Fail(error, "camera.intrinsics need a positive image size and focal lengths");
  }
  if (board.squares_x < 3 || board.squares_y < 3) {
    return Fail(error, "camera.board needs at least 3 x 3 squares");
  }
  if (!(board.square_size_m > 0.0 && std::isfinite(board.square_size_m))) {
    return Fail(error, "camera.board.square_size_m must be > 0");
  }
  if (!(board.distance_m > 0.1 && std::isfinite(board.distance_m))) {
    return Fail(error, "camera.board.distance_m must be > 0.1");
  }
  if (!(board.corner_sigma_px >= 0.0 && board.corner_sigma_px < 10.0)) {
    return Fail(error, "camera.board.corner_sigma_px must be in [0, 10)");
  }
  if (!(board.min_margin_px >= 0.0 && std::isfinite(board.min_margin_px))) {
    return Fail(error, "camera.board.min_margin_px must be finite and >= 0");
  }
  return true;
}

std::vector<Eigen::Vector3d> CheckerboardCorners(const CheckerboardOptions& board,
                                                 double square_size_m) {
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(static_cast<std::size_t>((board.squares_x - 1) * (board.squares_y - 1)));
  for (int j = 0; j < board.squares_y - 1; ++j) {
    for (int i = 0; i < board.squares_x - 1; ++i) {
      corners.emplace_back(i * square_size_m, j * square_size_m, 0.0);
    }
  }
  return corners;
}

CameraSimulator::CameraSimulator(const CameraSimulatorOptions& options, const SensorRig& rig,
                                 double scale, Random& rng)
    : options_(options), rig_(rig), scale_(scale), rng_(rng) {
  assert(options.IsValid(nullptr));
  assert(scale > 0.0);
  if (options.source == CameraPoseSource::kCheckerboardPnp) {
    T_ws_ = PlaceBoard(options.board, rig).Inverse();
  } else {
    T_ws_.R = rng.Rotation();
    const double m = options.world_max_translation_m;
    for (int i = 0; i < 3; ++i) T_ws_.t[i] = rng.Uniform(-m, m);
  }
}

void CameraSimulator::SimulateUntil(double end_s, SimulatedCamera* out) {
  const bool pnp = options_.source == CameraPoseSource::kCheckerboardPnp;
  std::optional<CheckerboardTracker> tracker;
  if (pnp) tracker.emplace(options_, scale_);
  const double period_s = 1.0 / options_.rate_hz;
  for (;; ++next_frame_) {
    const double t_s = static_cast<double>(next_frame_) * period_s;
    if (t_s >= end_s) break;
    const Timestamp stamp = rig_.start() + DurationFromSeconds(t_s);
    const geometry::SE3<double> T_sc = rig_.CameraState(stamp).T_sx;
    if (pnp) {
      const auto tracked = tracker->Track((T_ws_ * T_sc).Inverse(), rng_);
      if (tracked) {
        StampedPose pose = ToStampedPose(stamp, tracked->T_board_c);
        pose.covariance = tracked->covariance;
        out->poses.push_back(pose);
      } else {
        ++out->frames_without_pose;
      }
      continue;
    }
    geometry::SE3<double> T_wc = T_ws_ * T_sc;
    const Eigen::Vector3d rotation_noise = rng_.Gaussian3(options_.rotation_sigma_rad);
    const Eigen::Vector3d translation_noise = rng_.Gaussian3(options_.translation_sigma_m);
    T_wc.R = geometry::ExpSO3<double>(rotation_noise) * T_wc.R;
    T_wc.t = (T_wc.t + translation_noise) / scale_;
    out->poses.push_back(ToStampedPose(stamp, T_wc));
  }
}

SimulatedCamera SimulateCamera(const CameraSimulatorOptions& options, const SensorRig& rig,
                               double duration_s, double scale, Random& rng) {
  assert(duration_s > 0.0);
  CameraSimulator simulator(options, rig, scale, rng);
  SimulatedCamera out;
  out.T_ws = simulator.T_ws();
  simulator.SimulateUntil(duration_s, &out);
  return out;
}

}  // namespace radcal::sim
