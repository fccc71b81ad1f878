// `radcal camera-poses`: the camera egomotion T_wc of a recording, computed from its raw frames,
// as the TUM file that `radcal calibrate --camera-poses` reads.
//
// Offline, every frame counts: the frames are read straight from the grabber (no capture thread,
// no queue that could drop one) and processed in file order. Each frame ends in exactly one of two
// ways, a pose or a reason. Frames without a pose are left out of the TUM file, never filled with
// an interpolation or the last pose, because the calibration would take a guess for a
// measurement; the summary counts them by reason so that a user sees at once why a recording gave
// fewer poses than frames.
//
// The world and scale of the poses depend on the mode:
//   chessboard, apriltag  the target's frame, in metres (scale 1), all poses in segment 0;
//   vo                    the camera frame of a segment's first keyframe, in the segment's own
//                         unknown scale; every re-initialisation after a loss of tracking starts a
//                         new segment, and the TUM file carries the segment ids as
//                         `# segment <id>` comment lines (tum_poses.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "commands.hpp"
#include "radcal/camera/load_camera_model.hpp"
#include "radcal/camera_capture/euroc_folder_grabber.hpp"
#include "radcal/camera_capture/video_capture_grabber.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/fiducial/apriltag_pose_estimator.hpp"
#include "radcal/fiducial/chessboard_pose_estimator.hpp"
#include "radcal/io/decimal_time.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/sources/frame_pose_estimator.hpp"
#include "radcal/vo/visual_odometry.hpp"

namespace radcal::cli {
namespace {

constexpr const char* kCommand = "camera-poses";

// Problems of the source itself (a damaged image, a missing file) are printed with their detail
// for the first few; after that only the summary counts them, so a broken recording cannot bury
// the summary under thousands of lines.
constexpr int kMaxProblemDetails = 10;

Error Usage(const std::string& message) {
  return Error{ErrorCode::kInvalidArgument, std::string(kCommand) + ": " + message};
}

/// The whole of `text` as a number of type T (std::from_chars: no sign for unsigned, no blanks).
template <typename T>
std::optional<T> ParseWhole(const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

/// "COLS,ROWS,SQUARE_M": the board's inner corners along x and y and its square edge [m].
Result<fiducial::ChessboardOptions> ParseBoard(const std::string& text) {
  const Error malformed = Usage(
      "option --board expects COLS,ROWS,SQUARE_M (inner corners along x and y, square edge in "
      "metres, e.g. 9,6,0.10), got '" +
      text + "'");
  const std::size_t first = text.find(',');
  const std::size_t second = first == std::string::npos ? first : text.find(',', first + 1);
  if (second == std::string::npos || text.find(',', second + 1) != std::string::npos) {
    return malformed;
  }
  const auto cols = ParseWhole<unsigned>(text.substr(0, first));
  const auto rows = ParseWhole<unsigned>(text.substr(first + 1, second - first - 1));
  const auto square_m = ParseWhole<double>(text.substr(second + 1));
  // 1000 corners bound the detector's work and keep the counts within int.
  if (!cols || !rows || !square_m || *cols > 1000 || *rows > 1000 || !std::isfinite(*square_m) ||
      *square_m <= 0.0) {
    return malformed;
  }
  fiducial::ChessboardOptions options;
  options.inner_corners_x = static_cast<int>(*cols);
  options.inner_corners_y = static_cast<int>(*rows);
  options.square_size_m = *square_m;
  if (std::string why; !options.IsValid(&why)) return Usage("--board " + text + ": " + why);
  return options;
}

/// The source named on the command line (--images or --video), not yet opened.
std::unique_ptr<camera_capture::FrameGrabber> MakeGrabber(const CommandLine& command_line,
                                                          Timestamp video_start) {
  if (const auto images = command_line.Value("--images")) {
    return std::make_unique<camera_capture::EurocFolderGrabber>(*images);
  }
  camera_capture::VideoCaptureGrabberOptions options;
  options.kind = camera_capture::VideoSourceKind::kVideoFile;
  options.target = *command_line.Value("--video");
  options.file_start = video_start;
  return camera_capture::MakeVideoCaptureGrabber(options);
}

}  // namespace

int RunCameraPoses(const Arguments& args) {
  CommandLine command_line(
      kCommand,
      "Computes the camera pose T_wc of every frame of a recording (an EuRoC image folder or a\n"
      "video file) and writes them as a TUM file for `radcal calibrate --camera-poses`. Frames\n"
      "without a pose are left out, never filled; the summary says how many and why.\n"
      "  vo          targetless monocular visual odometry: one unknown scale per segment, the\n"
      "              segment ids travel in '# segment <id>' comment lines of the TUM file\n"
      "  chessboard  metric poses in the board frame (needs --board)\n"
      "  apriltag    metric poses in the frame of one AprilTag (needs --tag-size)",
      {
          {"--images", "DIR", "EuRoC camera folder: DIR/data.csv and the images in DIR/data/"},
          {"--video", "FILE", "video file; frame stamps from the file's presentation times"},
          {"--video-start", "S", "stamp of the video's first frame [s] (default 0)"},
          {"--intrinsics", "FILE", "OpenCV calibration YAML or Kalibr camchain (required)"},
          {"--kalibr-camera", "NAME", "camera of a Kalibr camchain (default cam0)"},
          {"--mode", "MODE", "vo | chessboard | apriltag (required)"},
          {"--board", "COLS,ROWS,SQUARE_M",
           "chessboard inner corners along x and y, square edge [m], e.g. 9,6,0.10"},
          {"--tag-family", "NAME", "AprilTag family (default tag36h11)"},
          {"--tag-id", "N", "id of the tag whose frame is the world (default 0)"},
          {"--tag-size", "M", "edge of the tag's black square [m]"},
          {"--out", "FILE", "TUM pose file to write (required)"},
      });
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;

  const auto intrinsics = command_line.String("--intrinsics", std::nullopt);
  const auto kalibr_camera = command_line.String("--kalibr-camera", "cam0");
  const auto mode = command_line.String("--mode", std::nullopt);
  const auto out = command_line.String("--out", std::nullopt);
  const auto tag_family = command_line.String("--tag-family", "tag36h11");
  const auto tag_id = command_line.Unsigned("--tag-id", 0);
  if (const Error* error = FirstError(intrinsics, kalibr_camera, mode, out, tag_family, tag_id))
    return UsageFailure(*error);
  if (command_line.Has("--images") == command_line.Has("--video")) {
    return UsageFailure(Usage("give exactly one of --images DIR and --video FILE"));
  }
  Timestamp video_start;
  if (const auto start_text = command_line.Value("--video-start")) {
    if (!command_line.Has("--video")) {
      return UsageFailure(Usage("--video-start needs --video"));
    }
    const Result<Timestamp> start = io::ParseDecimalSeconds(*start_text);
    if (!start.ok()) return UsageFailure(Usage("--video-start: " + start.error().message));
    video_start = *start;
  }
  if (*mode != "vo" && *mode != "chessboard" && *mode != "apriltag") {
    return UsageFailure(Usage("unknown --mode '" + *mode + "' (vo, chessboard, apriltag)"));
  }
  const bool chessboard = *mode == "chessboard";
  const bool apriltag = *mode == "apriltag";
  if (chessboard != command_line.Has("--board")) {
    return UsageFailure(Usage(chessboard ? "--mode chessboard needs --board COLS,ROWS,SQUARE_M"
                                         : "--board is only for --mode chessboard"));
  }
  if (apriltag != command_line.Has("--tag-size") ||
      (!apriltag && (command_line.Has("--tag-family") || command_line.Has("--tag-id")))) {
    return UsageFailure(Usage(apriltag ? "--mode apriltag needs --tag-size M"
                                       : "--tag-family, --tag-id and --tag-size are only for "
                                         "--mode apriltag"));
  }
  std::optional<fiducial::ChessboardOptions> board_options;
  if (chessboard) {
    Result<fiducial::ChessboardOptions> board = ParseBoard(*command_line.Value("--board"));
    if (!board.ok()) return UsageFailure(board.error());
    board_options = *board;
  }
  std::optional<double> tag_size_m;
  if (apriltag) {
    const Result<double> size = command_line.Double("--tag-size", std::nullopt, 1e-4, 100.0);
    if (!size.ok()) return UsageFailure(size.error());
    // Keeps the id within int; AprilTagPoseEstimator::Create rejects one beyond the family.
    if (*tag_id > 1'000'000) return UsageFailure(Usage("--tag-id is beyond every tag family"));
    tag_size_m = *size;
  }

  const Result<camera::CameraModel> camera = camera::LoadCameraModel(*intrinsics, *kalibr_camera);
  if (!camera.ok()) {
    std::fprintf(stderr, "radcal camera-poses: --intrinsics %s\n",
                 camera.error().ToString().c_str());
    return kExitFailure;
  }
  if (std::string why; !camera->IsValid(&why)) {
    std::fprintf(stderr, "radcal camera-poses: --intrinsics %s: %s\n", intrinsics->c_str(),
                 why.c_str());
    return kExitFailure;
  }

  // The estimator of the mode keeps its own state for the whole recording.
  sources::FramePoseOptions pose_options;
  if (chessboard) {
    pose_options.mode = sources::FramePoseMode::kChessboard;
    pose_options.chessboard = *board_options;
  } else if (apriltag) {
    pose_options.mode = sources::FramePoseMode::kAprilTag;
    pose_options.apriltag.family = *tag_family;
    pose_options.apriltag.layout =
        fiducial::AprilTagLayout::SingleTag(static_cast<int>(*tag_id), *tag_size_m);
  }
  Result<std::unique_ptr<sources::FramePoseEstimator>> created =
      sources::FramePoseEstimator::Create(*camera, pose_options);
  if (!created.ok()) return UsageFailure(Usage(created.error().message));
  const std::unique_ptr<sources::FramePoseEstimator> estimator = std::move(*created);
  const vo::VisualOdometry* odometry = estimator->odometry();

  const std::unique_ptr<camera_capture::FrameGrabber> grabber =
      MakeGrabber(command_line, video_start);
  if (Status opened = grabber->Open(); !opened.ok()) {
    std::fprintf(stderr, "radcal camera-poses: %s\n", opened.error().ToString().c_str());
    return kExitFailure;
  }

  std::vector<StampedPose> poses;
  std::map<std::string, std::size_t> left_out;
  std::size_t frames = 0;
  int problems_shown = 0;
  const auto leave_out = [&](const std::string& reason, const std::string& detail) {
    ++left_out[reason];
    if (detail.empty()) return;
    if (problems_shown < kMaxProblemDetails) {
      std::fprintf(stderr, "radcal camera-poses: warning: %s\n", detail.c_str());
    } else if (problems_shown == kMaxProblemDetails) {
      std::fprintf(stderr, "radcal camera-poses: further problems are only counted\n");
    }
    ++problems_shown;
  };
  std::optional<Timestamp> last_stamp;
  bool size_mismatch_shown = false;
  for (bool more = true; more;) {
    camera_capture::GrabOutcome grabbed = grabber->Grab();
    switch (grabbed.status) {
      case camera_capture::GrabStatus::kEndOfStream:
        more = false;
        continue;
      case camera_capture::GrabStatus::kLost:
        std::fprintf(stderr, "radcal camera-poses: the source went away after %zu frames: %s\n",
                     frames, grabbed.detail.c_str());
        return kExitFailure;
      case camera_capture::GrabStatus::kCorrupt:
        ++frames;
        leave_out("corrupt_frame", grabbed.detail);
        continue;
      case camera_capture::GrabStatus::kMissing:
        ++frames;
        leave_out("missing_file", grabbed.detail);
        continue;
      case camera_capture::GrabStatus::kMalformed:
        ++frames;
        leave_out("malformed_entry", grabbed.detail);
        continue;
      case camera_capture::GrabStatus::kFrame:
        break;
    }
    ++frames;
    const std::optional<cv::Mat> gray = sources::ToGray(grabbed.image);
    if (!gray) {
      leave_out("corrupt_frame", "frame at " + io::FormatDecimalSeconds(grabbed.stamp) +
                                     " s is not an 8-bit image with 1, 3 or 4 channels");
      continue;
    }
    // Time must advance for the calibration's spline and for the TUM file; a repeated stamp is a
    // duplicate frame.
    if (last_stamp && grabbed.stamp <= *last_stamp) {
      leave_out("stamp_not_increasing", "frame at " + io::FormatDecimalSeconds(grabbed.stamp) +
                                            " s is not after the previous frame at " +
                                            io::FormatDecimalSeconds(*last_stamp) + " s");
      continue;
    }
    last_stamp = grabbed.stamp;
    if (!size_mismatch_shown &&
        (gray->cols != camera->width_px || gray->rows != camera->height_px)) {
      // Every frame of that size fails; say why once instead of leaving only a count.
      std::fprintf(
          stderr,
          "radcal camera-poses: warning: frames are %d x %d px, the intrinsics %d x %d px\n",
          gray->cols, gray->rows, camera->width_px, camera->height_px);
      size_mismatch_shown = true;
    }
    sources::FrameOutcome outcome = estimator->Process(*gray, grabbed.stamp);
    if (outcome.pose) {
      poses.push_back(*outcome.pose);
    } else {
      leave_out(outcome.reason, {});
    }
  }

  std::size_t left_out_total = 0;
  for (const auto& [reason, count] : left_out) left_out_total += count;
  std::printf("radcal camera-poses: %s, %s\n", mode->c_str(), grabber->Describe().c_str());
  std::printf("  frames                %zu\n", frames);
  std::printf("  posed                 %zu\n", poses.size());
  std::printf("  left out              %zu\n", left_out_total);
  int reason_width = 0;
  for (const auto& [reason, count] : left_out) {
    reason_width = std::max(reason_width, static_cast<int>(reason.size()));
  }
  for (const auto& [reason, count] : left_out) {
    std::printf("    %-*s  %zu\n", reason_width, reason.c_str(), count);
  }
  if (odometry) {
    std::set<std::uint32_t> segments;
    for (const StampedPose& pose : poses) segments.insert(pose.segment);
    std::printf("  segments              %zu (tracking lost %zu times)\n", segments.size(),
                odometry->counters().tracking_losses);
  }
  if (poses.empty()) {
    std::fprintf(stderr, "radcal camera-poses: no frame gave a pose; %s not written\n",
                 out->c_str());
    return kExitFailure;
  }
  if (Status written = io::WriteTumPoses(*out, poses); !written.ok()) {
    std::fprintf(stderr, "radcal camera-poses: %s\n", written.error().ToString().c_str());
    return kExitFailure;
  }
  std::printf("wrote %s (%zu poses, %s)\n", out->c_str(), poses.size(),
              odometry ? "scale unknown, one per segment" : "metric");
  return kExitOk;
}

}  // namespace radcal::cli
