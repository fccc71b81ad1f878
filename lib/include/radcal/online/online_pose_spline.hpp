// OnlinePoseSpline: the camera egomotion T_wc(t) as an SO(3) + R^3 B-spline of order 4 that is
// extended as poses arrive, at a bounded cost per pose.
//
// The batch fit (spline/pose_spline_fit.hpp) solves every control point from every pose; run per
// pose on a 60 s window that would cost a Ceres problem of ~1200 knots 30 times a second. Here
// the spline is a fixed-lag smoother instead, on the same grid, with the same residuals, weights
// and acceleration prior as the batch fit:
//   - the grid starts at the piece's first pose; a pose in segment j needs control points
//     j .. j + 3, and the ones still missing are appended (extrapolated at constant rate);
//   - only the newest `free_knots` control points are solved; the older ones are held. They are
//     solved from the poses of the segments that touch them (fewer than free_knots + 3 segments),
//     with the held control points as constants: position in closed form (the curve is linear in
//     its control points), rotation by Gauss-Newton with the spline's analytic left-perturbation
//     Jacobians (so3_spline.hpp);
//   - a control point is held once free_knots newer ones exist: by then every segment it shapes
//     has all its poses (free_knots > 4), and the next free_knots - 4 knots' data have pulled on it
//     through their shared segments, so it stays close to where the batch fit puts it
//     (tests/online compare both with the simulator's truth);
//   - segments with fewer than min_poses_per_segment poses get the batch fit's prior on the
//     angular and linear acceleration at mid-segment, so a knot beyond the newest pose, or one in
//     a gap, is determined.
// The first solve waits for the batch fit's minimum (K poses spanning at least one segment) and
// solves every control point of the piece, from the poses interpolated at the knots' peaks.
// Poses closer than min_pose_spacing to the previous one used are skipped, so the work per pose
// is bounded whatever the pose rate: at most (free_knots + 3) dt / min_pose_spacing + 1 poses and
// free_knots control points per solve.
//
// Sliding window: TrimBefore drops the control points whose segments end before the window's
// begin (PopFront); the other control points, and hence every value on the rest of the domain,
// stay bit-identical. Free control points are never dropped.
//
// One piece is one continuous stretch of one camera world and scale: a new camera segment
// (StampedPose::segment) or a gap in the poses starts a new piece, which the owner
// (sliding_window.hpp) decides. Units are the poses' (camera units for positions).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "radcal/calib/camera_velocity.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/spline/pose_spline_fit.hpp"
#include "radcal/spline/so3_spline.hpp"
#include "radcal/spline/vector_spline.hpp"

namespace radcal::online {

struct OnlinePoseSplineOptions {
  /// Knot spacing, as spline::PoseSplineFitOptions::dt.
  Duration dt = std::chrono::milliseconds(50);
  /// Newest control points solved at each pose; the older ones are held (> 4, see above). On
  /// 60 s of simulated handheld poses (1 mrad, 2 mm, 30 Hz) the fixed-lag velocities differ from
  /// the batch fit's by 27 % of the batch fit's own error against the truth with 6, 8 % with 8
  /// and under 1 % with 12; a pose costs about 17 us of CPU with 8 and 25 us with 12
  /// (bench/sliding_window_bench.cpp).
  int free_knots = 12;
  /// Weights of the pose residuals and of the acceleration prior, as in the batch fit.
  double rotation_sigma_rad = 1e-3;
  double position_sigma_m = 1e-3;
  int min_poses_per_segment = 2;
  double angular_acceleration_sigma_radps2 = 10.0;
  double linear_acceleration_sigma_mps2 = 10.0;
  /// Gauss-Newton iterations of the rotation per pose, and for the first solve of a piece. One
  /// per pose suffices: each control point is solved again at every pose while it is free (about
  /// 18 times at 30 Hz), and 2 or 3 iterations gave the same errors to four digits.
  int max_iterations = 1;
  int first_solve_max_iterations = 20;
  /// A pose closer than this to the previous pose the spline used is skipped (0: none is).
  Duration min_pose_spacing = std::chrono::milliseconds(5);

  /// False with a message naming the first invalid field.
  bool IsValid(std::string* error) const;
  /// The batch fit's options with the same knot spacing, weights and prior.
  spline::PoseSplineFitOptions BatchEquivalent() const;
};

/// The work of the last solve, for the cost bound (tests) and the status display.
struct OnlinePoseSplineWork {
  std::size_t poses = 0;        // pose residuals in the local problem
  std::size_t priors = 0;       // acceleration priors in the local problem
  std::size_t free_knots = 0;   // control points solved
  int rotation_iterations = 0;  // Gauss-Newton iterations of the rotation
};

class OnlinePoseSpline {
 public:
  static constexpr int kOrder = 4;

  /// A piece starting at `first` (grid t0 = first.stamp). Asserts options.IsValid(nullptr).
  OnlinePoseSpline(const StampedPose& first, const OnlinePoseSplineOptions& options);

  /// Adds a pose of the same world and scale. Precondition: pose.stamp > last_stamp(), finite
  /// values, unit quaternion (the owner refuses anything else). Returns false when the pose was
  /// skipped (closer than min_pose_spacing to the previous one used).
  bool AddPose(const StampedPose& pose);

  /// Drops the control points that no time >= begin needs, except free ones.
  void TrimBefore(Timestamp begin);

  /// True once the first solve ran: Evaluate and the splines are meaningful on [begin, end).
  bool HasCurve() const { return solved_; }
  /// The half-open domain of the curve; equal to each other before HasCurve().
  Timestamp begin() const { return rotation_.t0(); }
  Timestamp end() const { return solved_ ? rotation_.end_time() : rotation_.t0(); }
  bool Contains(Timestamp t) const { return solved_ && rotation_.Contains(t); }

  /// First and last pose the piece was given (skipped ones included), and their camera segment.
  Timestamp first_stamp() const { return first_stamp_; }
  Timestamp last_stamp() const { return last_stamp_; }
  std::uint32_t segment() const { return segment_; }
  /// Poses given, and those the spline used.
  std::size_t poses_added() const { return poses_added_; }
  std::size_t poses_used() const { return poses_used_; }

  /// The camera's velocity and angular velocity at t (camera frame), nullopt outside the domain.
  std::optional<calib::CameraVelocitySample> Evaluate(Timestamp t) const;
  /// A copy of the curve for calib's motion measures; HasCurve() required.
  calib::CameraVelocity ToCameraVelocity() const;

  const spline::So3Spline<kOrder>& rotation() const { return rotation_; }
  const spline::R3Spline<kOrder>& position() const { return position_; }
  std::size_t num_knots() const { return rotation_.num_knots(); }
  /// Poses kept for the next local problem.
  std::size_t num_recent_poses() const { return recent_.size(); }
  const OnlinePoseSplineWork& last_work() const { return last_work_; }

 private:
  struct RecentPose {
    Timestamp stamp;
    Eigen::Quaterniond q_wc;  // normalised
    Eigen::Matrix3d R_wc;
    Eigen::Vector3d p_wc;
  };

  void AppendKnotsFor(Timestamp t);
  void InitialiseKnotsFromPoses();
  void Solve(std::size_t first_free, int max_iterations);
  void SolvePosition(std::size_t first_free);
  int SolveRotation(std::size_t first_free, int max_iterations);
  void DropUnneededPoses();
  std::size_t FirstFree() const;

  OnlinePoseSplineOptions options_;
  spline::So3Spline<kOrder> rotation_;
  spline::R3Spline<kOrder> position_;
  std::deque<RecentPose> recent_;
  /// Segments of the current local problem that receive the acceleration prior.
  std::vector<std::size_t> sparse_segments_;
  bool solved_ = false;
  Timestamp first_stamp_;
  Timestamp last_stamp_;
  Timestamp last_used_stamp_;
  std::uint32_t segment_ = 0;
  std::size_t poses_added_ = 0;
  std::size_t poses_used_ = 0;
  OnlinePoseSplineWork last_work_;
};

}  // namespace radcal::online
