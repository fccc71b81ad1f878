// TUM trajectory files: the camera egomotion input T_wc.
//
// One pose per line, `timestamp tx ty tz qx qy qz qw`, fields separated by spaces or tabs, the
// quaternion in the TUM order (x, y, z, w; radcal prints quaternions as [w, x, y, z] elsewhere,
// the file keeps its standard). The pose is T_world_body: p_world = q * p_body + t. Lines whose
// first non-blank character is '#' are comments; blank lines are skipped; a final line without a
// newline is read like any other; one trailing '\r' per line (CRLF files) is ignored.
//
// The reader is strict, because a silently misread trajectory produces a confident wrong
// calibration:
//   - exactly 8 fields per line;
//   - the timestamp is parsed exactly (decimal_time.hpp: no double, no exponent);
//   - the other 7 fields must be finite decimal numbers;
//   - the quaternion norm must be within 1e-3 of 1. It is then normalised, except when it already
//     is unit to rounding level (|norm^2 - 1| <= 1e-15), where dividing by the norm would only flip
//     last bits; so a file written by WriteTumPoses reads back bit-exactly;
//   - timestamps strictly increase; a duplicate or earlier time names both lines.
// The first violation ends reading with an error `source:line: expected ..., found ...`.
//
// The writer formats the timestamp with 9 fractional digits and every double with the shortest
// text that reads back to the same bits (std::to_chars), so write -> read is bit-exact.
//
// Scale segments (StampedPose::segment). Monocular odometry restarts its world and scale at every
// re-initialisation, and a calibration must never fit one scale across two of them, so the segment
// has to survive the file. TUM has no field for it; radcal keeps it in a comment line
//   # segment <id>
// before the first pose of every segment, which every other TUM tool skips like any comment, so
// the file stays standard. The writer emits markers only when some pose has a segment other than
// 0; a trajectory that lies entirely in segment 0 is written exactly as without segments. The
// reader gives every pose the id of the last marker above it (0 before the first). A comment whose
// first word is `segment` is a marker and must be exactly that word and one decimal id below 2^32;
// anything else (`# segment`, `# segment one`, `# segment 1 2`) is an error naming the line,
// because a misread marker would silently merge two scales. Other comments are ignored as before.
//
// Pose covariances (StampedPose::covariance). A fiducial pose knows how sure it is, and the batch
// calibration weights each camera pose by that, so the covariance has to survive the file too. It
// is kept in a comment line directly after the pose line it belongs to:
//   # covariance c00 c01 c02 c03 c04 c05 c11 c12 c13 c14 c15 c22 ... c45 c55
// the 21 upper-triangular entries of the symmetric 6 x 6 matrix, row by row (c_ij is row i,
// column j; the reader mirrors them into the lower triangle). The parameter order is that of
// StampedPose: [d_theta_x, d_theta_y, d_theta_z, d_p_x, d_p_y, d_p_z], the rotation error as a
// LEFT perturbation in the world frame, R_wb = Exp(d_theta) R_wb_true [rad], then the position
// error of the body in the world frame [pose units: metres for metric poses]; so the rotation
// block (indices 0-2) is in rad^2, the position block (3-5) in pose units^2 and the cross terms
// in rad x pose units. Poses without a covariance have no such line, so a trajectory without
// any covariance is written exactly as without this feature, and poses with and without one may
// alternate. The writer formats the entries like the pose fields (shortest round trip), so
// write -> read is bit-exact.
// The reader is as strict as with the markers, because a misattributed covariance would silently
// give one pose the weight of another. A comment whose first word is `covariance` is a covariance
// line (so a free-text comment must not start with that word), and it is an error naming the
// line unless
//   - it has exactly 21 further fields, each a finite decimal number;
//   - the line directly above it is a pose line: not a blank line, another comment, a segment
//     marker or a second covariance line for the same pose (the writer never separates them, and
//     a covariance that is not next to its pose would be ambiguous to a human reader);
//   - the matrix is positive definite (its Cholesky factorisation succeeds with a finite factor).
#pragma once

#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"

namespace radcal::io {

/// Reads a TUM file pose by pose, so that a recording of hours never sits in memory. Each problem
/// is returned by Next() as ReadTumPoses would report it; a caller that stops there is as strict as
/// ReadTumPoses, one that calls Next() again goes on after the bad line (a bad pose line is
/// dropped, and a later pose must still be later than the last good one), as a replay that must
/// survive a damaged line does. A read error ends reading.
class TumPoseReader {
 public:
  /// Errors: kNotFound / kIoError.
  static Result<TumPoseReader> Open(const std::filesystem::path& path);
  /// Reads from a stream the caller keeps alive.
  TumPoseReader(std::istream& in, std::string_view source_name);

  TumPoseReader(TumPoseReader&&) noexcept;
  TumPoseReader& operator=(TumPoseReader&&) noexcept;
  ~TumPoseReader();

  /// The next pose (with its covariance line, when one follows it), std::nullopt at the end of
  /// the file, or the first problem since the last call.
  Result<std::optional<StampedPose>> Next();

 private:
  struct State;
  explicit TumPoseReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// Reads a TUM file. Errors: kNotFound / kIoError for the file, kParseError for its contents.
Result<std::vector<StampedPose>> ReadTumPoses(const std::filesystem::path& path);

/// Reads TUM text from a stream; `source_name` names it in error messages.
Result<std::vector<StampedPose>> ReadTumPoses(std::istream& in, std::string_view source_name);

/// Formats poses as TUM text, one line each, '\n' terminated, with a `# segment <id>` line before
/// each segment's first pose when any segment is not 0 and a `# covariance ...` line after each
/// pose that has a covariance (see above). Fails with kInvalidArgument (naming the pose index) on
/// a non-finite value, a quaternion norm off by more than 1e-3, timestamps that do not strictly
/// increase, or a covariance that is not finite, not symmetric (beyond 1e-9 of its largest entry)
/// or not positive definite: anything the reader would reject is never written. A covariance that
/// is symmetric only to rounding (G P G^T computed in double) is written as its symmetric part
/// (P + P^T) / 2, which is what reads back; an exactly symmetric one reads back bit-exactly.
Result<std::string> FormatTumPoses(std::span<const StampedPose> poses);

/// FormatTumPoses, then WriteFileAtomically.
Status WriteTumPoses(const std::filesystem::path& path, std::span<const StampedPose> poses);

}  // namespace radcal::io
