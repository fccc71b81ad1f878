#include "radcal/io/tum_poses.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string_view>
#include <vector>

#include "radcal/io/atomic_file.hpp"
#include "radcal/io/decimal_time.hpp"
#include "text_input.hpp"

namespace radcal::io {

namespace {

constexpr std::size_t kTumFieldCount = 8;
constexpr double kQuaternionNormTolerance = 1e-3;
// A quaternion normalised in double has |norm^2 - 1| of a few machine epsilons (2.2e-16 each).
// Dividing such a quaternion by its norm again changes nothing but its last bits, so it is kept
// as read; this keeps write -> read bit-exact.
constexpr double kAlreadyUnitTolerance = 1e-15;

std::string FormatNorm(double norm) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", norm);
  return buffer;
}

bool IsCommentOrBlank(std::string_view line) {
  for (const char c : line) {
    if (c == ' ' || c == '\t') continue;
    return c == '#';
  }
  return true;
}

constexpr std::string_view kSegmentWord = "segment";

/// For a comment line: nullopt if it is not a segment marker (its first word after '#' is not
/// exactly `segment`), else the marker's id or the parse error of a malformed one.
std::optional<Result<std::uint32_t>> ParseSegmentMarker(std::string_view line,
                                                        std::vector<std::string_view>* fields) {
  const std::size_t hash = line.find('#');
  internal::SplitOnBlanks(line.substr(hash + 1), fields);
  if (fields->empty() || (*fields)[0] != kSegmentWord) return std::nullopt;
  const auto malformed = [&] {
    return Error{ErrorCode::kParseError,
                 "expected a segment marker '# segment <id>' with one id "
                 "below 2^32, found " +
                     internal::Quote(line.substr(hash))};
  };
  if (fields->size() != 2) return malformed();
  Result<std::uint32_t> id = internal::ParseUint32((*fields)[1], "the segment id");
  if (!id.ok()) return malformed();
  return id;
}

}  // namespace

Result<std::vector<StampedPose>> ReadTumPoses(std::istream& in, std::string_view source_name) {
  constexpr const char* kFieldNames[kTumFieldCount] = {"timestamp", "tx", "ty", "tz",
                                                       "qx",        "qy", "qz", "qw"};
  std::vector<StampedPose> poses;
  std::vector<std::string_view> fields;
  internal::LineReader reader(in);
  std::string_view line;
  std::size_t previous_line = 0;
  std::uint32_t segment = 0;  // of the last marker; 0 before the first
  while (reader.Next(&line)) {
    const std::size_t line_number = reader.line_number();
    const auto fail = [&](std::string_view message) {
      return internal::ParseErrorAt(source_name, line_number, message);
    };
    if (IsCommentOrBlank(line)) {
      std::optional<Result<std::uint32_t>> marker = ParseSegmentMarker(line, &fields);
      if (marker) {
        if (!marker->ok()) return fail(marker->error().message);
        segment = **marker;
      }
      continue;
    }
    internal::SplitOnBlanks(line, &fields);
    if (fields.size() != kTumFieldCount) {
      return fail("expected 8 fields (timestamp tx ty tz qx qy qz qw), found " +
                  std::to_string(fields.size()));
    }
    Result<Timestamp> stamp = ParseDecimalSeconds(fields[0]);
    if (!stamp.ok()) return fail("timestamp: " + stamp.error().message);
    double values[kTumFieldCount - 1];
    for (std::size_t k = 1; k < kTumFieldCount; ++k) {
      Result<double> value = internal::ParseFiniteDouble(fields[k], kFieldNames[k]);
      if (!value.ok()) return fail(value.error().message);
      values[k - 1] = *value;
    }
    StampedPose pose;
    pose.stamp = *stamp;
    pose.segment = segment;
    pose.p_world_body = Eigen::Vector3d(values[0], values[1], values[2]);
    // Eigen's constructor takes (w, x, y, z); the file has x y z w.
    pose.q_world_body = Eigen::Quaterniond(values[6], values[3], values[4], values[5]);
    const double squared_norm = pose.q_world_body.squaredNorm();
    const double norm = std::sqrt(squared_norm);
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
      return fail("expected a unit quaternion (norm within 1e-3 of 1), found norm " +
                  FormatNorm(norm));
    }
    if (std::abs(squared_norm - 1.0) > kAlreadyUnitTolerance) pose.q_world_body.normalize();

    if (!poses.empty() && pose.stamp <= poses.back().stamp) {
      const bool duplicate = pose.stamp == poses.back().stamp;
      return fail(std::string("expected a timestamp after ") +
                  FormatDecimalSeconds(poses.back().stamp) + " (line " +
                  std::to_string(previous_line) + "), found " +
                  (duplicate ? "the same time " : "the earlier time ") +
                  FormatDecimalSeconds(pose.stamp) + "; timestamps must strictly increase");
    }
    poses.push_back(pose);
    previous_line = line_number;
  }
  if (reader.failed()) return internal::ReadErrorAfter(source_name, reader.line_number());
  return poses;
}

Result<std::vector<StampedPose>> ReadTumPoses(const std::filesystem::path& path) {
  Result<std::ifstream> file = internal::OpenForReading(path);
  if (!file.ok()) return file.error();
  return ReadTumPoses(*file, path.string());
}

Result<std::string> FormatTumPoses(std::span<const StampedPose> poses) {
  std::string out;
  out.reserve(poses.size() * 120);
  // Markers only when they carry information: a single segment 0 keeps today's plain TUM bytes.
  const bool mark_segments = std::any_of(poses.begin(), poses.end(),
                                         [](const StampedPose& pose) { return pose.segment != 0; });
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StampedPose& pose = poses[i];
    const auto fail = [&](std::string_view message) {
      return Error{ErrorCode::kInvalidArgument,
                   "pose " + std::to_string(i) + ": " + std::string(message)};
    };
    const Eigen::Quaterniond& q = pose.q_world_body;
    if (!pose.p_world_body.allFinite() || !q.coeffs().allFinite()) {
      return fail("position or quaternion is not finite");
    }
    if (!(std::abs(q.norm() - 1.0) <= kQuaternionNormTolerance)) {
      return fail("quaternion norm " + FormatNorm(q.norm()) + " is not within 1e-3 of 1");
    }
    if (i > 0 && pose.stamp <= poses[i - 1].stamp) {
      return fail("timestamp " + FormatDecimalSeconds(pose.stamp) + " is not after " +
                  FormatDecimalSeconds(poses[i - 1].stamp));
    }
    if (mark_segments && (i == 0 || pose.segment != poses[i - 1].segment)) {
      out += "# ";
      out += kSegmentWord;
      out += ' ';
      out += std::to_string(pose.segment);
      out += '\n';
    }
    AppendDecimalSeconds(out, pose.stamp);
    for (const double value : {pose.p_world_body.x(), pose.p_world_body.y(), pose.p_world_body.z(),
                               q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      internal::AppendShortest(out, value);
    }
    out += '\n';
  }
  return out;
}

Status WriteTumPoses(const std::filesystem::path& path, std::span<const StampedPose> poses) {
  Result<std::string> text = FormatTumPoses(poses);
  if (!text.ok()) {
    return Error{text.error().code, path.string() + ": " + text.error().message};
  }
  return WriteFileAtomically(path, *text);
}

}  // namespace radcal::io
