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
#pragma once

#include <filesystem>
#include <istream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"

namespace radcal::io {

/// Reads a TUM file. Errors: kNotFound / kIoError for the file, kParseError for its contents.
Result<std::vector<StampedPose>> ReadTumPoses(const std::filesystem::path& path);

/// Reads TUM text from a stream; `source_name` names it in error messages.
Result<std::vector<StampedPose>> ReadTumPoses(std::istream& in, std::string_view source_name);

/// Formats poses as TUM text, one line each, '\n' terminated, with a `# segment <id>` line before
/// each segment's first pose when any segment is not 0 (see above). Fails with kInvalidArgument
/// (naming the pose index) on a non-finite value, a quaternion norm off by more than 1e-3, or
/// timestamps that do not strictly increase: anything the reader would reject is never written.
Result<std::string> FormatTumPoses(std::span<const StampedPose> poses);

/// FormatTumPoses, then WriteFileAtomically.
Status WriteTumPoses(const std::filesystem::path& path, std::span<const StampedPose> poses);

}  // namespace radcal::io
