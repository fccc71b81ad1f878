#include "radcal/io/tum_poses.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>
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
constexpr std::string_view kCovarianceWord = "covariance";

using Matrix6d = Eigen::Matrix<double, 6, 6>;
constexpr std::size_t kCovarianceEntryCount = 21;  // the upper triangle of a 6 x 6 matrix
// A covariance computed as G P G^T in double is symmetric only to rounding, a few eps of its
// largest entry; anything beyond 1e-9 of it is no covariance but a bug upstream.
constexpr double kSymmetryTolerance = 1e-9;

/// The id of a segment marker, given the words of its comment (`fields`, the first being
/// `segment`) and the comment itself from '#' on for the message.
Result<std::uint32_t> ParseSegmentMarker(const std::vector<std::string_view>& fields,
                                         std::string_view comment) {
  const auto malformed = [&] {
    return Error{ErrorCode::kParseError,
                 "expected a segment marker '# segment <id>' with one id "
                 "below 2^32, found " +
                     internal::Quote(comment)};
  };
  if (fields.size() != 2) return malformed();
  Result<std::uint32_t> id = internal::ParseUint32(fields[1], "the segment id");
  if (!id.ok()) return malformed();
  return id;
}

std::string CovarianceEntryName(int row, int col) {
  return "covariance entry c" + std::to_string(row) + std::to_string(col);
}

/// LLT of a finite symmetric matrix; Eigen only rejects a non-positive pivot, so a factor that
/// overflowed to inf or NaN on the way is checked as well.
bool IsPositiveDefinite(const Matrix6d& covariance) {
  const Eigen::LLT<Matrix6d> llt(covariance);
  return llt.info() == Eigen::Success && llt.matrixLLT().allFinite();
}

std::string SmallestEigenvalueText(const Matrix6d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(covariance, Eigen::EigenvaluesOnly);
  return FormatNorm(eigen.eigenvalues()[0]);
}

/// The matrix of a covariance line, given its words (`fields`, the first being `covariance`):
/// the 21 upper-triangular entries row by row, mirrored into the lower triangle.
Result<Matrix6d> ParseCovariance(const std::vector<std::string_view>& fields) {
  if (fields.size() != kCovarianceEntryCount + 1) {
    return Error{ErrorCode::kParseError,
                 "expected a covariance line '# covariance c00 c01 ... c55' with the 21 "
                 "upper-triangular entries row by row, found " +
                     std::to_string(fields.size() - 1) + " numbers"};
  }
  Matrix6d covariance;
  std::size_t k = 1;
  for (int row = 0; row < 6; ++row) {
    for (int col = row; col < 6; ++col) {
      Result<double> value =
          internal::ParseFiniteDouble(fields[k++], CovarianceEntryName(row, col));
      if (!value.ok()) return value.error();
      covariance(row, col) = *value;
      covariance(col, row) = *value;
    }
  }
  if (!IsPositiveDefinite(covariance)) {
    return Error{ErrorCode::kParseError,
                 "expected a positive definite covariance, found smallest eigenvalue " +
                     SmallestEigenvalueText(covariance)};
  }
  return covariance;
}

/// The symmetric matrix that a pose's covariance is written as, or why it cannot be written.
/// Entries that are already symmetric are kept bit for bit; rounding-level asymmetry is averaged
/// (halves added, so that no sum can overflow).
Result<Matrix6d> WritableCovariance(const Matrix6d& covariance) {
  if (!covariance.allFinite()) {
    return Error{ErrorCode::kInvalidArgument, "covariance is not finite"};
  }
  const double tolerance = kSymmetryTolerance * covariance.cwiseAbs().maxCoeff();
  Matrix6d symmetric = covariance;
  for (int row = 0; row < 6; ++row) {
    for (int col = row + 1; col < 6; ++col) {
      const double upper = covariance(row, col);
      const double lower = covariance(col, row);
      if (upper == lower) continue;
      if (!(std::abs(upper - lower) <= tolerance)) {
        std::string message =
            "covariance is not symmetric (c" + std::to_string(row) + std::to_string(col) + " = ";
        internal::AppendShortest(message, upper);
        message += ", c" + std::to_string(col) + std::to_string(row) + " = ";
        internal::AppendShortest(message, lower);
        message += ")";
        return Error{ErrorCode::kInvalidArgument, message};
      }
      symmetric(row, col) = 0.5 * upper + 0.5 * lower;
      symmetric(col, row) = symmetric(row, col);
    }
  }
  if (!IsPositiveDefinite(symmetric)) {
    return Error{ErrorCode::kInvalidArgument,
                 "covariance is not positive definite (smallest eigenvalue " +
                     SmallestEigenvalueText(symmetric) + ")"};
  }
  return symmetric;
}

}  // namespace

// A pose is complete only when the line after it is known not to be its covariance line, so the
// reader keeps the last parsed pose in `pending` and hands it out when the next pose line (or the
// end of the file) is read.
struct TumPoseReader::State {
  State(std::istream& in, std::string name) : reader(in), source_name(std::move(name)) {}

  std::unique_ptr<std::ifstream> file;  // set when the reader opened the file itself
  internal::LineReader reader;
  std::string source_name;
  std::vector<std::string_view> fields;
  std::optional<StampedPose> pending;
  std::optional<Timestamp> last_stamp;  // of the last pose accepted, pending or returned
  std::size_t previous_line = 0;        // of that pose
  bool previous_line_is_pose = false;   // the line directly above is that pose's
  std::uint32_t segment = 0;            // of the last marker; 0 before the first

  Result<std::optional<StampedPose>> Next();
};

Result<std::optional<StampedPose>> TumPoseReader::State::Next() {
  constexpr const char* kFieldNames[kTumFieldCount] = {"timestamp", "tx", "ty", "tz",
                                                       "qx",        "qy", "qz", "qw"};
  std::string_view line;
  while (reader.Next(&line)) {
    const std::size_t line_number = reader.line_number();
    const auto fail = [&](std::string_view message) {
      return internal::ParseErrorAt(source_name, line_number, message);
    };
    if (IsCommentOrBlank(line)) {
      const bool directly_after_pose = previous_line_is_pose;
      previous_line_is_pose = false;
      const std::size_t hash = line.find('#');
      if (hash == std::string_view::npos) continue;  // blank
      internal::SplitOnBlanks(line.substr(hash + 1), &fields);
      if (fields.empty()) continue;
      if (fields[0] == kSegmentWord) {
        Result<std::uint32_t> id = ParseSegmentMarker(fields, line.substr(hash));
        if (!id.ok()) return fail(id.error().message);
        segment = *id;
      } else if (fields[0] == kCovarianceWord) {
        if (!pending) {
          return fail(
              "expected a covariance line directly after the pose line it belongs to, found "
              "one before any pose");
        }
        if (pending->covariance) {
          return fail(
              "expected one covariance line per pose, found a second one for the pose on line " +
              std::to_string(previous_line));
        }
        if (!directly_after_pose) {
          return fail(
              "expected a covariance line directly after the pose line it belongs to, found "
              "other lines between it and the pose on line " +
              std::to_string(previous_line));
        }
        Result<Matrix6d> covariance = ParseCovariance(fields);
        if (!covariance.ok()) return fail(covariance.error().message);
        pending->covariance = *covariance;
      }
      continue;
    }
    previous_line_is_pose = false;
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

    if (last_stamp && pose.stamp <= *last_stamp) {
      const bool duplicate = pose.stamp == *last_stamp;
      return fail(std::string("expected a timestamp after ") + FormatDecimalSeconds(*last_stamp) +
                  " (line " + std::to_string(previous_line) + "), found " +
                  (duplicate ? "the same time " : "the earlier time ") +
                  FormatDecimalSeconds(pose.stamp) + "; timestamps must strictly increase");
    }
    std::optional<StampedPose> complete = std::move(pending);
    pending = pose;
    last_stamp = pose.stamp;
    previous_line = line_number;
    previous_line_is_pose = true;
    if (complete) return complete;
  }
  if (reader.failed()) return internal::ReadErrorAfter(source_name, reader.line_number());
  std::optional<StampedPose> last = std::move(pending);
  pending.reset();
  return last;
}

TumPoseReader::TumPoseReader(std::unique_ptr<State> state) : state_(std::move(state)) {}

TumPoseReader::TumPoseReader(std::istream& in, std::string_view source_name)
    : state_(std::make_unique<State>(in, std::string(source_name))) {}

TumPoseReader::TumPoseReader(TumPoseReader&&) noexcept = default;
TumPoseReader& TumPoseReader::operator=(TumPoseReader&&) noexcept = default;
TumPoseReader::~TumPoseReader() = default;

Result<TumPoseReader> TumPoseReader::Open(const std::filesystem::path& path) {
  Result<std::ifstream> opened = internal::OpenForReading(path);
  if (!opened.ok()) return opened.error();
  auto file = std::make_unique<std::ifstream>(std::move(*opened));
  auto state = std::make_unique<State>(*file, path.string());
  state->file = std::move(file);
  return TumPoseReader(std::move(state));
}

Result<std::optional<StampedPose>> TumPoseReader::Next() {
  if (state_->reader.failed()) {
    return Error{ErrorCode::kIoError, state_->source_name + ": reading ended at a read error"};
  }
  return state_->Next();
}

Result<std::vector<StampedPose>> ReadTumPoses(std::istream& in, std::string_view source_name) {
  TumPoseReader reader(in, source_name);
  std::vector<StampedPose> poses;
  while (true) {
    Result<std::optional<StampedPose>> next = reader.Next();
    if (!next.ok()) return next.error();
    if (!*next) return poses;
    poses.push_back(std::move(**next));
  }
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
    std::optional<Matrix6d> covariance;
    if (pose.covariance) {
      Result<Matrix6d> writable = WritableCovariance(*pose.covariance);
      if (!writable.ok()) return fail(writable.error().message);
      covariance = *writable;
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
    if (covariance) {
      out += "# ";
      out += kCovarianceWord;
      for (int row = 0; row < 6; ++row) {
        for (int col = row; col < 6; ++col) {
          out += ' ';
          internal::AppendShortest(out, (*covariance)(row, col));
        }
      }
      out += '\n';
    }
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
