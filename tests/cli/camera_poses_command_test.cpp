// End-to-end tests of `radcal camera-poses`: frames rendered along the simulator's camera
// trajectory, written as a EuRoC folder or an MJPG video with OpenCV intrinsics, through the real
// executable; the TUM poses against the true trajectory, the summary's counts, and the exit codes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../fiducial/fiducial_test_support.hpp"
#include "../fiducial/rendered_sequence.hpp"
#include "../support/temp_folder.hpp"
#include "../vo/rendered_sequence.hpp"
#include "../vo/vo_test_support.hpp"
#include "radcal/fiducial/apriltag_family.hpp"
#include "radcal/fiducial/apriltag_layout.hpp"
#include "radcal/io/decimal_time.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/render/render_scene.hpp"
#include "radcal/render/renderer.hpp"
#include "run_radcal.hpp"

namespace radcal {
namespace {

namespace fs = std::filesystem;
using testing_support::ReadAll;
using testing_support::RunRadcal;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// OpenCV calibration YAML, as OpenCV's calibration sample writes it.
void WriteOpenCvIntrinsics(const fs::path& path, const camera::CameraModel& camera) {
  cv::FileStorage storage(path.string(), cv::FileStorage::WRITE);
  storage << "image_width" << camera.width_px << "image_height" << camera.height_px;
  storage << "camera_matrix" << cv::Mat(camera.CameraMatrix());
  storage << "distortion_coefficients" << cv::Mat(camera.distortion_coefficients, true);
}

// A EuRoC camera folder: data.csv with the stamps, data/<ns>.png with the frames.
void WriteEurocFolder(const fs::path& folder, const std::vector<Timestamp>& stamps,
                      const std::vector<cv::Mat>& frames) {
  fs::create_directories(folder / "data");
  std::ofstream csv(folder / "data.csv");
  csv << "#timestamp [ns],filename\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string name = std::to_string(stamps[i].ns()) + ".png";
    csv << stamps[i].ns() << "," << name << "\n";
    ASSERT_TRUE(cv::imwrite((folder / "data" / name).string(), frames[i]));
  }
}

// The count of a summary line "<key>   <count>" (leading blanks ignored); nullopt if absent.
std::optional<std::size_t> SummaryCount(const std::string& output, const std::string& key) {
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t begin = line.find_first_not_of(' ');
    if (begin == std::string::npos || line.compare(begin, key.size(), key) != 0) continue;
    const std::size_t after = begin + key.size();
    if (after >= line.size() || line[after] != ' ') continue;
    std::istringstream rest(line.substr(after));
    std::size_t count = 0;
    if (rest >> count) return count;
  }
  return std::nullopt;
}

// The fiducial tests' board (fiducial::test::ChessboardTestBoard) as --board gives it.
constexpr const char* kBoardArgument = "11,8,0.06";

// Frames of the chessboard recording that look the other way: the board is certainly out of
// view, whatever the trajectory does.
constexpr std::size_t kLookAwayFrames[] = {7, 8, 9};

// Three seconds of the agile trajectory at 10 Hz, rendered once for the whole suite, with a
// corrupt image and a listed file that does not exist appended to the folder's csv.
class CameraPosesCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new testing::TempFolder();
    camera_ = new camera::CameraModel(
        fiducial::test::TestCamera(camera::DistortionModel::kRadialTangential));
    WriteOpenCvIntrinsics(Intrinsics(), *camera_);
    const sim::CheckerboardOptions board = fiducial::test::ChessboardTestBoard();
    const sim::Scenario scenario = fiducial::test::AgileBoardScenario(board, 3.0, 11);
    truth_ = new std::vector<geometry::SE3<double>>(fiducial::test::TruePoses(scenario));
    stamps_ = new std::vector<Timestamp>();
    for (std::size_t j = 0; j < truth_->size(); ++j) {
      stamps_->push_back(scenario.rig.start() + std::chrono::milliseconds(100) * j);
    }
    for (const std::size_t j : kLookAwayFrames) {
      (*truth_)[j].R = (*truth_)[j].R * geometry::ExpSO3<double>(Eigen::Vector3d(0, 3.0, 0));
    }
    // Supersampling 3 and 2 gray levels of noise: the corners then carry the detector's ~0.03 px
    // of systematic error and ~0.01 px of noise, the noise-free case of the fiducial tests.
    const render::RenderScene scene =
        render::CheckerboardScene(board, geometry::SE3<double>::Identity());
    const render::Renderer renderer(*camera_, 3);
    frames_ = new std::vector<cv::Mat>();
    for (std::size_t j = 0; j < truth_->size(); ++j) {
      render::RenderOptions options;
      options.supersampling = 3;
      options.noise_sigma_gray = 2.0;
      options.noise_seed = j + 1;
      frames_->push_back(renderer.Render(scene, (*truth_)[j], options));
    }
    WriteEurocFolder(Images(), *stamps_, *frames_);
    // Damage: an undecodable image and a listed image that is not there.
    const Timestamp after = stamps_->back() + std::chrono::milliseconds(100);
    std::ofstream(Images() / "data" / "corrupt.png") << "not a png";
    std::ofstream csv(Images() / "data.csv", std::ios::app);
    csv << after.ns() << ",corrupt.png\n"
        << (after + std::chrono::milliseconds(100)).ns() << ",gone.png\n";
  }
  static void TearDownTestSuite() {
    delete folder_;
    delete camera_;
    delete truth_;
    delete stamps_;
    delete frames_;
  }
  static fs::path Path(const std::string& name) { return folder_->path() / name; }
  static fs::path Images() { return Path("board"); }
  static fs::path Intrinsics() { return Path("intrinsics.yaml"); }
  static std::string Common() {
    return " --intrinsics " + Intrinsics().string() + " --mode chessboard --board " +
           kBoardArgument;
  }

  // The frame index of a pose stamp; -1 if it is no frame's.
  static int FrameOf(Timestamp stamp, Duration tolerance) {
    for (std::size_t j = 0; j < stamps_->size(); ++j) {
      const Duration difference = stamp - (*stamps_)[j];
      if (difference <= tolerance && -difference <= tolerance) return static_cast<int>(j);
    }
    return -1;
  }

  struct PoseErrors {
    double rms_rotation_deg = 0.0;
    double rms_translation_m = 0.0;
    double max_rotation_deg = 0.0;
    double max_translation_m = 0.0;
  };

  // Every pose against the truth of its frame; every frame whose board is out of view is absent,
  // every frame whose board (with its white border) is well inside the image is present.
  static PoseErrors CheckPoses(const std::vector<StampedPose>& poses, Duration stamp_tolerance) {
    PoseErrors errors;
    std::vector<bool> posed(truth_->size(), false);
    const std::vector<Eigen::Vector3d> corners =
        fiducial::test::BoardPoints(fiducial::test::ChessboardTestBoard().squares_x - 1,
                                    fiducial::test::ChessboardTestBoard().squares_y - 1,
                                    fiducial::test::ChessboardTestBoard().square_size_m);
    const std::vector<Eigen::Vector3d> outline =
        fiducial::test::BoardOutline(fiducial::test::ChessboardTestBoard());
    for (const StampedPose& pose : poses) {
      EXPECT_EQ(pose.segment, 0u);
      const int j = FrameOf(pose.stamp, stamp_tolerance);
      EXPECT_GE(j, 0) << "pose at " << io::FormatDecimalSeconds(pose.stamp) << " is no frame's";
      if (j < 0) continue;
      posed[static_cast<std::size_t>(j)] = true;
      const geometry::SE3<double> T_wc{pose.q_world_body.toRotationMatrix(), pose.p_world_body};
      const fiducial::test::PoseErrorValues e =
          fiducial::test::PoseError(T_wc, (*truth_)[static_cast<std::size_t>(j)]);
      errors.rms_rotation_deg += std::pow(e.rotation_rad * kRadToDeg, 2);
      errors.rms_translation_m += std::pow(e.translation_m, 2);
      errors.max_rotation_deg = std::max(errors.max_rotation_deg, e.rotation_rad * kRadToDeg);
      errors.max_translation_m = std::max(errors.max_translation_m, e.translation_m);
    }
    errors.rms_rotation_deg = std::sqrt(errors.rms_rotation_deg / poses.size());
    errors.rms_translation_m = std::sqrt(errors.rms_translation_m / poses.size());
    for (std::size_t j = 0; j < truth_->size(); ++j) {
      if (!fiducial::test::AllInView(*camera_, (*truth_)[j], corners, 0.0)) {
        EXPECT_FALSE(posed[j]) << "frame " << j << " has its board out of view but a pose";
      } else if (fiducial::test::AllInView(*camera_, (*truth_)[j], outline, 4.0)) {
        EXPECT_TRUE(posed[j]) << "frame " << j << " shows the whole board but has no pose";
      }
    }
    for (const std::size_t j : kLookAwayFrames) EXPECT_FALSE(posed[j]);
    return errors;
  }

  struct CovarianceRange {
    double min_rotation_sigma_rad = std::numeric_limits<double>::infinity();
    double max_rotation_sigma_rad = 0.0;
    double min_position_sigma_m = std::numeric_limits<double>::infinity();
    double max_position_sigma_m = 0.0;
  };

  // Every pose has a covariance whose standard deviations are of the size PnP on this board can
  // give. The floor: ~0.01 px of corner noise over 88 corners spread r ~ 0.21 m at 1.2 m and
  // f = 500 px pins the best direction (rotation about the optical axis) to
  // 0.01 * 1.2 / (500 * 0.21 * sqrt(88)) ~ 1.2e-5 rad, and the depth to about as many metres.
  // The ceiling: the poses are within 0.18 deg (3e-3 rad) and 4.5 mm of the truth, so no sigma
  // can honestly reach 1e-2 rad or 1 cm; a covariance in degrees or without the pixel variance
  // (sigma^2 = 1 px^2, ~30 times too large) would.
  static CovarianceRange CheckCovariances(const std::vector<StampedPose>& poses) {
    CovarianceRange range;
    for (const StampedPose& pose : poses) {
      EXPECT_TRUE(pose.covariance.has_value()) << io::FormatDecimalSeconds(pose.stamp);
      if (!pose.covariance) continue;
      for (int k = 0; k < 6; ++k) {
        const double sigma = std::sqrt((*pose.covariance)(k, k));
        double& low = k < 3 ? range.min_rotation_sigma_rad : range.min_position_sigma_m;
        double& high = k < 3 ? range.max_rotation_sigma_rad : range.max_position_sigma_m;
        low = std::min(low, sigma);
        high = std::max(high, sigma);
      }
    }
    return range;
  }

  static testing::TempFolder* folder_;
  static camera::CameraModel* camera_;
  static std::vector<geometry::SE3<double>>* truth_;
  static std::vector<Timestamp>* stamps_;
  static std::vector<cv::Mat>* frames_;
};

testing::TempFolder* CameraPosesCommand::folder_ = nullptr;
camera::CameraModel* CameraPosesCommand::camera_ = nullptr;
std::vector<geometry::SE3<double>>* CameraPosesCommand::truth_ = nullptr;
std::vector<Timestamp>* CameraPosesCommand::stamps_ = nullptr;
std::vector<cv::Mat>* CameraPosesCommand::frames_ = nullptr;

// The fiducial tests' noise-free bounds (RMS 0.06 deg and 1.5 mm on this camera and board); no
// single pose may be off by more than three times that, which a wrong corner order or a
// misdetection (centimetres, degrees) far exceeds.
TEST_F(CameraPosesCommand, ChessboardFolderGivesMetricPosesAndCountsWhatIsLeftOut) {
  const fs::path out = Path("board.tum");
  std::string output;
  ASSERT_EQ(
      RunRadcal("camera-poses --images " + Images().string() + Common() + " --out " + out.string(),
                &output),
      0)
      << output;
  const Result<std::vector<StampedPose>> poses = io::ReadTumPoses(out);
  ASSERT_TRUE(poses.ok()) << poses.error().message;
  ASSERT_GT(poses->size(), truth_->size() / 2) << output;
  const std::string text = ReadAll(out);
  EXPECT_EQ(text.find("# segment"), std::string::npos) << "metric poses carry no segment markers";
  const PoseErrors errors = CheckPoses(*poses, Duration(0));
  std::printf("chessboard folder: %zu/%zu poses, RMS %.4f deg %.3f mm, max %.4f deg %.3f mm\n",
              poses->size(), truth_->size(), errors.rms_rotation_deg,
              1e3 * errors.rms_translation_m, errors.max_rotation_deg,
              1e3 * errors.max_translation_m);
  // Every pose carries the PnP covariance through the file, one line each.
  std::size_t covariance_lines = 0;
  for (std::size_t at = text.find("\n# covariance "); at != std::string::npos;
       at = text.find("\n# covariance ", at + 1)) {
    ++covariance_lines;
  }
  EXPECT_EQ(covariance_lines, poses->size());
  const CovarianceRange range = CheckCovariances(*poses);
  std::printf("chessboard folder: rotation sigma %.2e..%.2e rad, position sigma %.2e..%.2e m\n",
              range.min_rotation_sigma_rad, range.max_rotation_sigma_rad,
              range.min_position_sigma_m, range.max_position_sigma_m);
  EXPECT_GT(range.min_rotation_sigma_rad, 1e-5);
  EXPECT_LT(range.max_rotation_sigma_rad, 1e-2);
  EXPECT_GT(range.min_position_sigma_m, 1e-5);
  EXPECT_LT(range.max_position_sigma_m, 1e-2);
  EXPECT_LT(errors.rms_rotation_deg, 0.06);
  EXPECT_LT(errors.rms_translation_m, 1.5e-3);
  EXPECT_LT(errors.max_rotation_deg, 0.18);
  EXPECT_LT(errors.max_translation_m, 4.5e-3);

  // The summary: every listed entry is a frame, posed or left out for one reason.
  const std::size_t entries = truth_->size() + 2;
  EXPECT_EQ(SummaryCount(output, "frames"), entries) << output;
  EXPECT_EQ(SummaryCount(output, "posed"), poses->size()) << output;
  EXPECT_EQ(SummaryCount(output, "left out"), entries - poses->size()) << output;
  EXPECT_EQ(SummaryCount(output, "corrupt_frame"), 1u) << output;
  EXPECT_EQ(SummaryCount(output, "missing_file"), 1u) << output;
  const std::optional<std::size_t> not_found = SummaryCount(output, "not_found");
  ASSERT_TRUE(not_found.has_value()) << output;
  EXPECT_GE(*not_found, std::size(kLookAwayFrames));
  EXPECT_EQ(*not_found + 2, entries - poses->size()) << "only not_found and the damage: " << output;
  EXPECT_NE(output.find("gone.png"), std::string::npos) << "the missing file is named";
  EXPECT_EQ(SummaryCount(output, "segments"), std::nullopt) << "segments are for vo only";
}

// The same frames as an MJPG video at 10 frames/s: stamps from the file, from --video-start on.
// JPEG at OpenCV's default quality 95 adds quantisation noise of about one gray level on the
// board's 215 levels of contrast, small against the 2 levels rendered in, so the bounds are those
// of the folder.
TEST_F(CameraPosesCommand, ChessboardVideoIsStampedFromTheStartTime) {
  const fs::path video = Path("board.avi");
  {
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                           frames_->front().size(), false);
    ASSERT_TRUE(writer.isOpened());
    for (const cv::Mat& frame : *frames_) writer.write(frame);
  }
  const fs::path out = Path("video.tum");
  std::string output;
  ASSERT_EQ(RunRadcal("camera-poses --video " + video.string() + " --video-start " +
                          io::FormatDecimalSeconds(stamps_->front()) + Common() + " --out " +
                          out.string(),
                      &output),
            0)
      << output;
  const Result<std::vector<StampedPose>> poses = io::ReadTumPoses(out);
  ASSERT_TRUE(poses.ok()) << poses.error().message;
  EXPECT_EQ(SummaryCount(output, "frames"), truth_->size()) << output;
  ASSERT_GT(poses->size(), truth_->size() / 2) << output;
  // A video position is reported in milliseconds (CAP_PROP_POS_MSEC).
  const PoseErrors errors = CheckPoses(*poses, std::chrono::milliseconds(1));
  std::printf("chessboard video: %zu/%zu poses, RMS %.4f deg %.3f mm, max %.4f deg %.3f mm\n",
              poses->size(), truth_->size(), errors.rms_rotation_deg,
              1e3 * errors.rms_translation_m, errors.max_rotation_deg,
              1e3 * errors.max_translation_m);
  EXPECT_LT(errors.rms_rotation_deg, 0.06);
  EXPECT_LT(errors.rms_translation_m, 1.5e-3);
  EXPECT_LT(errors.max_rotation_deg, 0.18);
  EXPECT_LT(errors.max_translation_m, 4.5e-3);
}

TEST_F(CameraPosesCommand, UnusableInputsAndBadArgumentsFailWithTheirExitCodes) {
  const std::string images = " --images " + Images().string();
  const std::string out = " --out " + Path("never.tum").string();
  std::string output;

  // Exit 1: the intrinsics, the folder, the output, or not a single pose.
  const fs::path bad_intrinsics = Path("bad.yaml");
  std::ofstream(bad_intrinsics) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  EXPECT_EQ(RunRadcal("camera-poses" + images + " --intrinsics " + bad_intrinsics.string() +
                          " --mode chessboard --board " + kBoardArgument + out,
                      &output),
            1);
  EXPECT_NE(output.find("--intrinsics"), std::string::npos) << output;
  EXPECT_NE(output.find(bad_intrinsics.string() + ": missing key 'camera_matrix'"),
            std::string::npos)
      << output;

  EXPECT_EQ(
      RunRadcal("camera-poses --images " + Path("nowhere").string() + Common() + out, &output), 1);
  EXPECT_NE(output.find((Path("nowhere") / "data.csv").string() + ": no such file"),
            std::string::npos)
      << output;

  EXPECT_EQ(
      RunRadcal("camera-poses --video " + Path("nowhere.avi").string() + Common() + out, &output),
      1);
  EXPECT_NE(output.find("nowhere.avi"), std::string::npos) << output;

  // The first frames of the recording, which show the whole board: poses, but nowhere to write.
  const fs::path first_frames = Path("first_frames");
  WriteEurocFolder(first_frames, {(*stamps_)[0], (*stamps_)[1]}, {(*frames_)[0], (*frames_)[1]});
  EXPECT_EQ(RunRadcal("camera-poses --images " + first_frames.string() + Common() + " --out " +
                          (Path("no_such_folder") / "poses.tum").string(),
                      &output),
            1);
  EXPECT_EQ(SummaryCount(output, "posed"), 2u) << output;
  EXPECT_NE(output.find((Path("no_such_folder") / "poses.tum").string()), std::string::npos)
      << output;
  EXPECT_EQ(output.find("no frame gave a pose"), std::string::npos) << output;

  // Frames that give no pose at all (a lens cap: constant frames, which the odometry rejects):
  // the summary says why, and nothing is written.
  const fs::path capped = Path("capped");
  WriteEurocFolder(
      capped, {Timestamp(1'000'000'000), Timestamp(1'100'000'000)},
      {cv::Mat(480, 640, CV_8UC1, cv::Scalar(40)), cv::Mat(480, 640, CV_8UC1, cv::Scalar(40))});
  EXPECT_EQ(RunRadcal("camera-poses --images " + capped.string() + " --intrinsics " +
                          Intrinsics().string() + " --mode vo" + out,
                      &output),
            1);
  EXPECT_NE(output.find("no frame gave a pose"), std::string::npos) << output;
  EXPECT_EQ(SummaryCount(output, "posed"), 0u) << output;
  EXPECT_EQ(SummaryCount(output, "rejected: constant frame"), 2u) << output;
  EXPECT_FALSE(fs::exists(Path("never.tum")));

  // Exit 2: the command line.
  const std::string intrinsics = " --intrinsics " + Intrinsics().string();
  const struct {
    std::string args;
    std::string message;
  } usage_cases[] = {
      {images + intrinsics + " --mode chessboard --board 9,6" + out,
       "option --board expects COLS,ROWS,SQUARE_M"},
      {images + intrinsics + " --mode chessboard --board 9,6,-0.1" + out,
       "option --board expects COLS,ROWS,SQUARE_M"},
      {images + intrinsics + " --mode chessboard --board 9,x,0.1" + out,
       "option --board expects COLS,ROWS,SQUARE_M"},
      {images + intrinsics + " --mode chessboard --board 8,6,0.1" + out, "--board 8,6,0.1: "},
      {images + intrinsics + " --mode chessboard" + out, "--mode chessboard needs --board"},
      {images + intrinsics + " --mode vo --board 9,6,0.1" + out,
       "--board is only for --mode chessboard"},
      {images + intrinsics + " --mode apriltag" + out, "--mode apriltag needs --tag-size"},
      {images + intrinsics + " --mode apriltag --tag-size 0.1 --tag-family tag99" + out, "tag99"},
      {images + intrinsics + " --mode apriltag --tag-size 0.1 --tag-id 600" + out,
       "AprilTag layout tag 600"},
      {images + intrinsics + " --mode vo --tag-size 0.1" + out,
       "--tag-family, --tag-id and --tag-size are only for --mode apriltag"},
      {images + intrinsics + " --mode sift" + out, "unknown --mode 'sift'"},
      {intrinsics + " --mode vo" + out, "exactly one of --images DIR and --video FILE"},
      {images + " --video x.avi" + intrinsics + " --mode vo" + out,
       "exactly one of --images DIR and --video FILE"},
      {images + intrinsics + " --mode vo --video-start 3" + out, "--video-start needs --video"},
      {images + " --mode vo" + out, "option --intrinsics is required"},
  };
  for (const auto& c : usage_cases) {
    EXPECT_EQ(RunRadcal("camera-poses" + c.args, &output), 2) << c.args << "\n" << output;
    EXPECT_NE(output.find(c.message), std::string::npos) << c.args << "\n" << output;
  }
}

// One tag36h11 tag (id 5, 16 cm) seen from three sides at 0.8 m without noise, and one frame
// that looks away: the poses are in the tag's frame within the fiducial tests' single-tag bounds
// (1 degree, 1 cm: four corners with libapriltag's 0.1-0.25 px of systematic error).
TEST_F(CameraPosesCommand, AprilTagFramesGivePosesInTheTagFrame) {
  const Result<fiducial::AprilTagFamily> family = fiducial::AprilTagFamily::Create("tag36h11");
  ASSERT_TRUE(family.ok());
  const fiducial::AprilTagLayout layout = fiducial::AprilTagLayout::SingleTag(5, 0.16);
  const render::RenderScene scene = fiducial::test::AprilTagScene(*family, layout);
  std::vector<geometry::SE3<double>> views;
  for (const Eigen::Vector3d& phi :
       {Eigen::Vector3d(0.3, 0.2, 2.0), Eigen::Vector3d(-0.3, 0.1, 0.5),
        Eigen::Vector3d(0.1, -0.35, -1.0), Eigen::Vector3d(0, 3.0, 0)}) {
    geometry::SE3<double> T_wc;
    T_wc.R = geometry::ExpSO3<double>(phi);
    T_wc.t = -(T_wc.R * Eigen::Vector3d(0.02, -0.01, 0.8));
    views.push_back(T_wc);
  }
  std::vector<Timestamp> stamps;
  std::vector<cv::Mat> frames;
  for (std::size_t i = 0; i < views.size(); ++i) {
    stamps.push_back(Timestamp(1'000'000'000 + 50'000'000 * static_cast<std::int64_t>(i)));
    frames.push_back(render::RenderImage(scene, *camera_, views[i], {}));
  }
  WriteEurocFolder(Path("tag"), stamps, frames);
  const fs::path out = Path("tag.tum");
  std::string output;
  ASSERT_EQ(RunRadcal("camera-poses --images " + Path("tag").string() + " --intrinsics " +
                          Intrinsics().string() +
                          " --mode apriltag --tag-family tag36h11 --tag-id 5 --tag-size 0.16 "
                          "--out " +
                          out.string(),
                      &output),
            0)
      << output;
  const Result<std::vector<StampedPose>> poses = io::ReadTumPoses(out);
  ASSERT_TRUE(poses.ok()) << poses.error().message;
  ASSERT_EQ(poses->size(), 3u) << output;
  EXPECT_EQ(SummaryCount(output, "not_found"), 1u) << output;
  for (std::size_t i = 0; i < poses->size(); ++i) {
    const StampedPose& pose = (*poses)[i];
    EXPECT_EQ(pose.stamp, stamps[i]);
    EXPECT_EQ(pose.segment, 0u);
    const geometry::SE3<double> T_wc{pose.q_world_body.toRotationMatrix(), pose.p_world_body};
    const fiducial::test::PoseErrorValues e = fiducial::test::PoseError(T_wc, views[i]);
    EXPECT_LT(e.rotation_rad * kRadToDeg, 1.0) << "view " << i;
    EXPECT_LT(e.translation_m, 0.01) << "view " << i;
  }
  // Another tag id than the one in view: no pose at all.
  EXPECT_EQ(RunRadcal("camera-poses --images " + Path("tag").string() + " --intrinsics " +
                          Intrinsics().string() + " --mode apriltag --tag-id 4 --tag-size 0.16 " +
                          "--out " + Path("tag4.tum").string(),
                      &output),
            1)
      << output;
  EXPECT_EQ(SummaryCount(output, "not_found"), views.size()) << output;
}

// A hand over the lens: dark frames with sensor noise (not constant, so the odometry takes them as
// frames and loses its tracks instead of rejecting them), as in the odometry's own tests.
cv::Mat OccludedFrame(const camera::CameraModel& camera, std::uint64_t seed) {
  cv::Mat frame(camera.height_px, camera.width_px, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(frame, cv::RNG::NORMAL, 30.0, 2.0);
  return frame;
}

// Four seconds of the handheld trajectory in the textured room at 30 Hz (the odometry tests'
// sequence) with the lens covered from 1.5 s to 2 s. The odometry tracks segment 0 until the
// cover, loses it there and re-initialises into segment 1 after it; the TUM file carries both
// segments' markers, no pose lies under the cover, and each segment on its own is within the
// issue's 1 % of its path length after a similarity alignment (each has its own scale).
TEST(CameraPosesVo, TexturedRoomFolderGivesAccurateScaledPosesWithSegmentMarkers) {
  testing::TempFolder folder;
  vo::testing::RenderedSequence sequence(7, 4.0);
  const Timestamp cover_begin = sequence.stamp(0) + std::chrono::milliseconds(1500);
  const Timestamp cover_end = sequence.stamp(0) + std::chrono::milliseconds(2000);
  std::vector<Timestamp> stamps;
  std::vector<cv::Mat> frames;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    stamps.push_back(sequence.stamp(i));
    const bool covered = stamps.back() >= cover_begin && stamps.back() < cover_end;
    frames.push_back(covered ? OccludedFrame(sequence.camera, i) : sequence.Render(i));
  }
  WriteEurocFolder(folder.path() / "cam0", stamps, frames);
  WriteOpenCvIntrinsics(folder.path() / "intrinsics.yaml", sequence.camera);
  const fs::path out = folder.path() / "vo.tum";
  std::string output;
  ASSERT_EQ(RunRadcal("camera-poses --images " + (folder.path() / "cam0").string() +
                          " --intrinsics " + (folder.path() / "intrinsics.yaml").string() +
                          " --mode vo --out " + out.string(),
                      &output),
            0)
      << output;
  const Result<std::vector<StampedPose>> poses = io::ReadTumPoses(out);
  ASSERT_TRUE(poses.ok()) << poses.error().message;
  const std::string text = ReadAll(out);
  EXPECT_TRUE(text.starts_with("# segment 0\n")) << text.substr(0, 200);
  EXPECT_NE(text.find("\n# segment 1\n"), std::string::npos);
  EXPECT_EQ(SummaryCount(output, "frames"), sequence.size()) << output;
  EXPECT_EQ(SummaryCount(output, "posed"), poses->size()) << output;
  EXPECT_EQ(SummaryCount(output, "left out"), sequence.size() - poses->size()) << output;
  EXPECT_EQ(SummaryCount(output, "segments"), 2u) << output;
  EXPECT_NE(output.find("lost_tracking: "), std::string::npos) << output;
  // Initialisation needs ~20 px of parallax, under a second of handheld motion, at the start and
  // after the cover; everything else is tracked.
  const std::size_t covered_frames = 15;
  EXPECT_GE(poses->size(), sequence.size() - covered_frames - 2 * 30) << output;

  struct Segment {
    std::vector<Eigen::Vector3d> estimated;
    std::vector<Eigen::Vector3d> truth;
    double path_m = 0.0;
  };
  std::map<std::uint32_t, Segment> segments;
  std::size_t next = 0;
  for (const StampedPose& pose : *poses) {
    EXPECT_TRUE(pose.stamp < cover_begin || pose.stamp >= cover_end) << "a pose under the cover";
    EXPECT_EQ(pose.segment, pose.stamp < cover_begin ? 0u : 1u);
    while (next < sequence.size() && sequence.stamp(next) < pose.stamp) ++next;
    ASSERT_LT(next, sequence.size());
    ASSERT_EQ(sequence.stamp(next), pose.stamp) << "a pose at a stamp that is no frame's";
    Segment& segment = segments[pose.segment];
    segment.estimated.push_back(pose.p_world_body);
    segment.truth.push_back(sequence.T_sc(next).t);
    if (segment.truth.size() > 1) {
      segment.path_m += (segment.truth.back() - segment.truth[segment.truth.size() - 2]).norm();
    }
  }
  ASSERT_EQ(segments.size(), 2u);
  for (const auto& [id, segment] : segments) {
    ASSERT_GE(segment.estimated.size(), 10u) << "segment " << id;
    const vo::testing::Sim3Alignment alignment =
        vo::testing::AlignSim3(segment.estimated, segment.truth);
    std::printf("vo segment %u: %zu poses, path %.3f m, ATE RMS %.4f m (%.3f %%)\n", id,
                segment.estimated.size(), segment.path_m, alignment.ate_rms,
                100.0 * alignment.ate_rms / segment.path_m);
    EXPECT_LE(alignment.ate_rms, 0.01 * segment.path_m) << "segment " << id;
  }
}

}  // namespace
}  // namespace radcal
