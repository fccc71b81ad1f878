#include "radcal/io/tum_poses.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "temp_folder.hpp"

namespace radcal::io {
namespace {

using testing::TempFolder;
using testing::WriteWholeFile;

Result<std::vector<StampedPose>> ReadText(const std::string& text) {
  std::istringstream in(text);
  return ReadTumPoses(in, "poses.txt");
}

void ExpectBitIdentical(double expected, double actual, const char* what) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(expected), std::bit_cast<std::uint64_t>(actual))
      << what << ": " << expected << " vs " << actual;
}

std::vector<StampedPose> RandomTrajectory(std::size_t count) {
  std::mt19937_64 random(42);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_int_distribution<std::int64_t> step_ns(1, 50'000'000);
  std::vector<StampedPose> poses;
  std::int64_t t_ns = 1'700'000'000'123'456'789;
  for (std::size_t i = 0; i < count; ++i) {
    StampedPose pose;
    pose.stamp = Timestamp(t_ns);
    t_ns += step_ns(random);
    pose.p_world_body = Eigen::Vector3d(gauss(random), 1e6 * gauss(random), 1e-9 * gauss(random));
    pose.q_world_body =
        Eigen::Quaterniond(gauss(random), gauss(random), gauss(random), gauss(random)).normalized();
    poses.push_back(pose);
  }
  // Values that need all 17 significant digits or sit at the ends of the double range.
  poses[0].p_world_body = Eigen::Vector3d(0.1, 1.0 / 3.0, -1.2345678901234567e8);
  poses[1].p_world_body = Eigen::Vector3d(5e-324, -1.7976931348623157e308, -0.0);
  return poses;
}

TEST(TumPoses, WriteThenReadIsBitExact) {
  TempFolder folder;
  const auto path = folder.path() / "poses.txt";
  const std::vector<StampedPose> poses = RandomTrajectory(500);
  ASSERT_TRUE(WriteTumPoses(path, poses).ok());
  const Result<std::vector<StampedPose>> read = ReadTumPoses(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ((*read)[i].stamp.ns(), poses[i].stamp.ns());
    for (int k = 0; k < 3; ++k) {
      ExpectBitIdentical(poses[i].p_world_body[k], (*read)[i].p_world_body[k], "position");
    }
    for (int k = 0; k < 4; ++k) {
      ExpectBitIdentical(poses[i].q_world_body.coeffs()[k], (*read)[i].q_world_body.coeffs()[k],
                         "quaternion");
    }
  }
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"poses.txt"}));
}

TEST(TumPoses, WritesTumOrderWithNineFractionalDigits) {
  // Built in place: copying a StampedPose whose optional covariance is empty makes GCC 12 warn
  // (maybe-uninitialized, a false positive on std::optional<Eigen::Matrix>) under the sanitizers.
  std::vector<StampedPose> poses(1);
  StampedPose& pose = poses[0];
  pose.stamp = Timestamp(1'700'000'000'123'456'789);
  pose.p_world_body = Eigen::Vector3d(1.5, -2, 0.1);
  pose.q_world_body = Eigen::Quaterniond(0, 1, 0, 0);  // (w, x, y, z): 180 deg about x
  const Result<std::string> text = FormatTumPoses(poses);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, "1700000000.123456789 1.5 -2 0.1 1 0 0 0\n");
}

TEST(TumPoses, SkipsCommentsAndBlankLinesAndAcceptsTabsCrlfAndNoFinalNewline) {
  const Result<std::vector<StampedPose>> read = ReadText(
      "# timestamp tx ty tz qx qy qz qw\n"
      "\n"
      "   \t\n"
      "  # indented comment\n"
      "1.0\t0 0 0  0 0 0 1\r\n"
      "2.5 1 2 3 0 0 0.7071067811865476 0.7071067811865476");
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 2u);
  EXPECT_EQ((*read)[0].stamp.ns(), 1'000'000'000);
  EXPECT_EQ((*read)[1].stamp.ns(), 2'500'000'000);
  EXPECT_EQ((*read)[1].p_world_body, Eigen::Vector3d(1, 2, 3));
  // TUM order x y z w: a rotation about z.
  EXPECT_DOUBLE_EQ((*read)[1].q_world_body.z(), 0.7071067811865476);
  EXPECT_DOUBLE_EQ((*read)[1].q_world_body.w(), 0.7071067811865476);
  EXPECT_EQ((*read)[1].q_world_body.x(), 0.0);
}

TEST(TumPoses, NormalisesAQuaternionWithinTolerance) {
  const Result<std::vector<StampedPose>> read = ReadText("1 0 0 0 0 0 0.6 0.8004\n");
  ASSERT_TRUE(read.ok()) << read.error().message;
  const Eigen::Quaterniond& q = (*read)[0].q_world_body;
  // Normalisation divides by the norm 1.00032...; the result is unit to rounding (a few eps).
  EXPECT_NEAR(q.norm(), 1.0, 4e-16);
  EXPECT_NEAR(q.z(), 0.6 / std::hypot(0.6, 0.8004), 1e-16);
  EXPECT_NEAR(q.w(), 0.8004 / std::hypot(0.6, 0.8004), 1e-16);
}

struct MalformedCase {
  const char* name;
  std::string text;
  std::string message;
};

// Each case's text is refused as a parse error with exactly its message.
void ExpectEachIsAParseError(std::span<const MalformedCase> cases) {
  for (const MalformedCase& c : cases) {
    const Result<std::vector<StampedPose>> read = ReadText(c.text);
    ASSERT_FALSE(read.ok()) << c.name;
    EXPECT_EQ(read.error().code, ErrorCode::kParseError) << c.name;
    EXPECT_EQ(read.error().message, c.message) << c.name;
  }
}

TEST(TumPoses, RejectsMalformedInputWithLineAndExpectedVersusFound) {
  const std::string kGood = "1.0 0 0 0 0 0 0 1\n";
  const MalformedCase cases[] = {
      {"seven fields", kGood + "2.0 0 0 0 0 0 1\n",
       "poses.txt:2: expected 8 fields (timestamp tx ty tz qx qy qz qw), found 7"},
      {"nine fields", "1.0 0 0 0 0 0 0 1 5\n",
       "poses.txt:1: expected 8 fields (timestamp tx ty tz qx qy qz qw), found 9"},
      {"comma separated", "1.0,0,0,0,0,0,0,1\n",
       "poses.txt:1: expected 8 fields (timestamp tx ty tz qx qy qz qw), found 1"},
      {"non-numeric", "1.0 0 abc 0 0 0 0 1\n",
       "poses.txt:1: expected a number for ty, found 'abc'"},
      {"trailing garbage", "1.0 0 0 0 0 0 0 1x\n",
       "poses.txt:1: expected a number for qw, found '1x'"},
      {"nan", "1.0 0 0 nan 0 0 0 1\n", "poses.txt:1: expected a finite number for tz, found 'nan'"},
      {"inf", "1.0 inf 0 0 0 0 0 1\n", "poses.txt:1: expected a finite number for tx, found 'inf'"},
      {"overflow", "1.0 1e999 0 0 0 0 0 1\n",
       "poses.txt:1: expected a number within double range for tx, found '1e999'"},
      {"exponent timestamp", "1.7e9 0 0 0 0 0 0 1\n",
       "poses.txt:1: timestamp: expected decimal seconds like 1700000000.123456789 (optional sign, "
       "digits, optional point and up to 9 fractional digits, no exponent), found '1.7e9'"},
      {"nan timestamp", "nan 0 0 0 0 0 0 1\n",
       "poses.txt:1: timestamp: expected decimal seconds like 1700000000.123456789 (optional sign, "
       "digits, optional point and up to 9 fractional digits, no exponent), found 'nan'"},
      {"time backwards", "2.0 0 0 0 0 0 0 1\n# comment\n1.0 0 0 0 0 0 0 1\n",
       "poses.txt:3: expected a timestamp after 2.000000000 (line 1), found the earlier time "
       "1.000000000; timestamps must strictly increase"},
      {"duplicate time", kGood + "1.5 0 0 0 0 0 0 1\n1.500000000 0 0 0 0 0 0 1\n",
       "poses.txt:3: expected a timestamp after 1.500000000 (line 2), found the same time "
       "1.500000000; timestamps must strictly increase"},
      {"short quaternion", "1.0 0 0 0 0 0 0 0.9\n",
       "poses.txt:1: expected a unit quaternion (norm within 1e-3 of 1), found norm 0.9"},
      {"zero quaternion", "1.0 0 0 0 0 0 0 0\n",
       "poses.txt:1: expected a unit quaternion (norm within 1e-3 of 1), found norm 0"},
      {"just outside tolerance", "1.0 0 0 0 0 0 0 1.0011\n",
       "poses.txt:1: expected a unit quaternion (norm within 1e-3 of 1), found norm 1.0011"},
      {"truncated last line", kGood + "2.0 0 0 0 0",
       "poses.txt:2: expected 8 fields (timestamp tx ty tz qx qy qz qw), found 5"},
  };
  ExpectEachIsAParseError(cases);
}

// Poses in three segments, in the order visual odometry produces them (0, then 1 and 2 after
// re-initialisations), with one segment that reappears after another, which the format allows.
std::vector<StampedPose> SegmentedTrajectory() {
  std::vector<StampedPose> poses = RandomTrajectory(9);
  const std::uint32_t segments[] = {0, 0, 1, 1, 1, 4294967295u, 7, 7, 1};
  for (std::size_t i = 0; i < poses.size(); ++i) poses[i].segment = segments[i];
  return poses;
}

TEST(TumPoses, SegmentMarkersPrecedeTheFirstPoseOfEverySegmentAndReadBack) {
  const std::vector<StampedPose> poses = SegmentedTrajectory();
  const Result<std::string> text = FormatTumPoses(poses);
  ASSERT_TRUE(text.ok()) << text.error().message;
  // One marker per run of equal ids, each directly before the run's first pose.
  std::vector<std::string> markers;
  std::vector<std::size_t> poses_after_marker;
  std::istringstream lines(*text);
  std::size_t pose_lines = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("#")) {
      markers.push_back(line);
      poses_after_marker.push_back(pose_lines);
    } else {
      ++pose_lines;
    }
  }
  EXPECT_EQ(markers, (std::vector<std::string>{"# segment 0", "# segment 1", "# segment 4294967295",
                                               "# segment 7", "# segment 1"}));
  EXPECT_EQ(poses_after_marker, (std::vector<std::size_t>{0, 2, 5, 6, 8}));
  EXPECT_EQ(pose_lines, poses.size());

  const Result<std::vector<StampedPose>> read = ReadText(*text);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ((*read)[i].segment, poses[i].segment);
    EXPECT_EQ((*read)[i].stamp, poses[i].stamp);
    EXPECT_EQ((*read)[i].p_world_body, poses[i].p_world_body);
    EXPECT_EQ((*read)[i].q_world_body.coeffs(), poses[i].q_world_body.coeffs());
  }
}

TEST(TumPoses, ASingleSegmentZeroIsWrittenWithoutMarkers) {
  std::vector<StampedPose> poses(2);
  poses[0].stamp = Timestamp(1'000'000'000);
  poses[1].stamp = Timestamp(2'000'000'000);
  const Result<std::string> text = FormatTumPoses(poses);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, "1.000000000 0 0 0 0 0 0 1\n2.000000000 0 0 0 0 0 0 1\n");
  // A trajectory that starts in segment 0 and then changes does mark its first segment, so a
  // reader never has to guess where segment 0 ended.
  poses[1].segment = 3;
  EXPECT_EQ(FormatTumPoses(poses).value(),
            "# segment 0\n1.000000000 0 0 0 0 0 0 1\n# segment 3\n2.000000000 0 0 0 0 0 0 1\n");
}

TEST(TumPoses, ReaderTakesTheLastMarkerAndIgnoresOtherComments) {
  const Result<std::vector<StampedPose>> read = ReadText(
      "1 0 0 0 0 0 0 1\n"
      "# segment 5\n"
      "#segment 6\n"
      "# segments follow\n"
      "# a segment is a scale\n"
      "2 0 0 0 0 0 0 1\n"
      "  #\tsegment   2  \r\n"
      "3 0 0 0 0 0 0 1\n"
      "4 0 0 0 0 0 0 1\n");
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 4u);
  EXPECT_EQ((*read)[0].segment, 0u);  // before any marker
  EXPECT_EQ((*read)[1].segment, 6u);  // the later of two markers
  EXPECT_EQ((*read)[2].segment, 2u);  // blanks, tabs and CR around the words
  EXPECT_EQ((*read)[3].segment, 2u);  // a marker holds until the next one
}

TEST(TumPoses, RejectsMalformedSegmentMarkersWithTheLine) {
  const std::string kGood = "1.0 0 0 0 0 0 0 1\n";
  const MalformedCase cases[] = {
      {"no id", kGood + "# segment\n",
       "poses.txt:2: expected a segment marker '# segment <id>' with one id below 2^32, found "
       "'# segment'"},
      {"word id", "# segment one\n" + kGood,
       "poses.txt:1: expected a segment marker '# segment <id>' with one id below 2^32, found "
       "'# segment one'"},
      {"two ids", "# segment 1 2\n" + kGood,
       "poses.txt:1: expected a segment marker '# segment <id>' with one id below 2^32, found "
       "'# segment 1 2'"},
      {"negative", kGood + "# segment -1\n",
       "poses.txt:2: expected a segment marker '# segment <id>' with one id below 2^32, found "
       "'# segment -1'"},
      {"too large", kGood + "  # segment 4294967296\n",
       "poses.txt:2: expected a segment marker '# segment <id>' with one id below 2^32, found "
       "'# segment 4294967296'"},
      {"fraction", kGood + "# segment 1.5\n",
       "poses.txt:2: expected a segment marker '# segment <id>' with one id below 2^32, found "
       "'# segment 1.5'"},
  };
  ExpectEachIsAParseError(cases);
}

TEST(TumPoses, SegmentsSurviveAFileRoundTrip) {
  TempFolder folder;
  const auto path = folder.path() / "poses.tum";
  const std::vector<StampedPose> poses = SegmentedTrajectory();
  ASSERT_TRUE(WriteTumPoses(path, poses).ok());
  const Result<std::vector<StampedPose>> read = ReadTumPoses(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) EXPECT_EQ((*read)[i].segment, poses[i].segment);
}

TEST(TumPoses, CompleteLastLineWithoutNewlineIsRead) {
  const Result<std::vector<StampedPose>> read = ReadText("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->size(), 2u);
}

TEST(TumPoses, MissingFileIsNotFound) {
  TempFolder folder;
  const auto path = folder.path() / "missing.txt";
  const Result<std::vector<StampedPose>> read = ReadTumPoses(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(read.error().message, path.string() + ": no such file");
}

TEST(TumPoses, ErrorMessagesNameTheFilePath) {
  TempFolder folder;
  const auto path = folder.path() / "poses.txt";
  WriteWholeFile(path, "1 0 0 0 0 0 0 1\n2 0 0\n");
  const Result<std::vector<StampedPose>> read = ReadTumPoses(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().message, path.string() +
                                      ":2: expected 8 fields (timestamp tx ty tz qx qy qz qw), "
                                      "found 3");
}

TEST(TumPoses, WriterRefusesWhatTheReaderWouldReject) {
  std::vector<StampedPose> poses(2);
  poses[0].stamp = Timestamp(10);
  poses[1].stamp = Timestamp(10);
  Result<std::string> text = FormatTumPoses(poses);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(text.error().message, "pose 1: timestamp 0.000000010 is not after 0.000000010");

  poses[1].stamp = Timestamp(20);
  poses[1].p_world_body.y() = std::nan("");
  text = FormatTumPoses(poses);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, "pose 1: position or quaternion is not finite");

  poses[1].p_world_body.y() = 0;
  poses[1].q_world_body = Eigen::Quaterniond(2, 0, 0, 0);
  text = FormatTumPoses(poses);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, "pose 1: quaternion norm 2 is not within 1e-3 of 1");

  TempFolder folder;
  const Status status = WriteTumPoses(folder.path() / "bad.txt", poses);
  ASSERT_FALSE(status.ok());
  EXPECT_TRUE(folder.Entries().empty());
}

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// A random symmetric positive definite 6 x 6 matrix, A A^T plus a small diagonal, with entries
// that need all 17 significant digits; made exactly symmetric (A A^T in double need not be).
Matrix6d RandomCovariance(std::mt19937_64& random) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Matrix6d A;
  for (int k = 0; k < 36; ++k) A(k) = gauss(random);
  Matrix6d covariance = 1e-4 * A * A.transpose() + 1e-8 * Matrix6d::Identity();
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < row; ++col) covariance(row, col) = covariance(col, row);
  }
  return covariance;
}

void ExpectBitIdentical(const Matrix6d& expected, const Matrix6d& actual) {
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col) {
      SCOPED_TRACE(std::to_string(row) + "," + std::to_string(col));
      ExpectBitIdentical(expected(row, col), actual(row, col), "covariance");
    }
  }
}

// Three segments (SegmentedTrajectory) where only some poses have a covariance: the first pose
// of a segment, poses in the middle, the last pose, and runs without.
std::vector<StampedPose> SegmentedTrajectoryWithSomeCovariances() {
  std::vector<StampedPose> poses = SegmentedTrajectory();
  std::mt19937_64 random(7);
  for (const std::size_t i : {0u, 2u, 3u, 5u, 8u}) poses[i].covariance = RandomCovariance(random);
  // Values at the ends of the double range in an entry that leaves the matrix positive definite.
  (*poses[0].covariance)(0, 5) = (*poses[0].covariance)(5, 0) = 5e-324;
  (*poses[2].covariance)(1, 4) = (*poses[2].covariance)(4, 1) = -0.0;
  return poses;
}

// Entries c_ij = 10 i + j off the diagonal and 1000 + i on it (diagonally dominant, so positive
// definite): their order in the line shows the upper triangle row by row.
Matrix6d NumberedCovariance() {
  Matrix6d covariance;
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col) {
      covariance(row, col) =
          row == col ? 1000.0 + row : 10.0 * std::min(row, col) + std::max(row, col);
    }
  }
  return covariance;
}
constexpr const char* kNumberedCovarianceLine =
    "# covariance 1000 1 2 3 4 5 1001 12 13 14 15 1002 23 24 25 1003 34 35 1004 45 1005";

TEST(TumPoses, CovarianceLineFollowsItsPoseWithTheUpperTriangleRowByRow) {
  std::vector<StampedPose> poses(2);
  poses[0].stamp = Timestamp(1'000'000'000);
  poses[0].covariance = NumberedCovariance();
  poses[1].stamp = Timestamp(2'000'000'000);
  const Result<std::string> text = FormatTumPoses(poses);
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text, std::string("1.000000000 0 0 0 0 0 0 1\n") + kNumberedCovarianceLine +
                       "\n2.000000000 0 0 0 0 0 0 1\n");

  const Result<std::vector<StampedPose>> read = ReadText(*text);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 2u);
  ASSERT_TRUE((*read)[0].covariance.has_value());
  EXPECT_EQ(*(*read)[0].covariance, NumberedCovariance());  // the lower triangle mirrored
  EXPECT_FALSE((*read)[1].covariance.has_value());
}

TEST(TumPoses, CovariancesSurviveAFileRoundTripBitExactWithSegments) {
  TempFolder folder;
  const auto path = folder.path() / "poses.tum";
  const std::vector<StampedPose> poses = SegmentedTrajectoryWithSomeCovariances();
  ASSERT_TRUE(WriteTumPoses(path, poses).ok());
  const Result<std::vector<StampedPose>> read = ReadTumPoses(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE(i);
    const StampedPose& pose = (*read)[i];
    EXPECT_EQ(pose.stamp, poses[i].stamp);
    EXPECT_EQ(pose.segment, poses[i].segment);
    EXPECT_EQ(pose.p_world_body, poses[i].p_world_body);
    EXPECT_EQ(pose.q_world_body.coeffs(), poses[i].q_world_body.coeffs());
    ASSERT_EQ(pose.covariance.has_value(), poses[i].covariance.has_value());
    if (pose.covariance) ExpectBitIdentical(*poses[i].covariance, *pose.covariance);
  }
}

TEST(TumPoses, CovarianceLinesAddNothingElseToTheText) {
  const std::vector<StampedPose> with = SegmentedTrajectoryWithSomeCovariances();
  const std::vector<StampedPose> without = SegmentedTrajectory();
  const Result<std::string> text_with = FormatTumPoses(with);
  const Result<std::string> text_without = FormatTumPoses(without);
  ASSERT_TRUE(text_with.ok()) << text_with.error().message;
  ASSERT_TRUE(text_without.ok()) << text_without.error().message;
  EXPECT_EQ(text_without->find("covariance"), std::string::npos);
  // Each covariance line directly after the line of its pose; without them the text is the
  // plain one, byte for byte.
  std::istringstream lines(*text_with);
  std::string stripped;
  std::vector<std::size_t> poses_with_covariance;
  std::size_t pose_lines = 0;
  bool previous_is_pose = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("# covariance ")) {
      EXPECT_TRUE(previous_is_pose) << line;
      poses_with_covariance.push_back(pose_lines - 1);
      previous_is_pose = false;
      continue;
    }
    previous_is_pose = !line.starts_with("#");
    if (previous_is_pose) ++pose_lines;
    stripped += line + "\n";
  }
  EXPECT_EQ(poses_with_covariance, (std::vector<std::size_t>{0, 2, 3, 5, 8}));
  EXPECT_EQ(stripped, *text_without);
}

TEST(TumPoses, ReaderTakesCovarianceLinesWithBlanksTabsAndCrlfAndIgnoresOtherComments) {
  const std::string entries = std::string(kNumberedCovarianceLine).substr(13);
  const Result<std::vector<StampedPose>> read = ReadText(
      "# a covariance follows its pose\n"
      "1 0 0 0 0 0 0 1\n"
      "  #\tcovariance  " +
      entries +
      " \r\n"
      "2 0 0 0 0 0 0 1\n"
      "# covariances are optional\n"
      "3 0 0 0 0 0 0 1\n"
      "#covariance " +
      entries);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 3u);
  ASSERT_TRUE((*read)[0].covariance.has_value());
  EXPECT_EQ(*(*read)[0].covariance, NumberedCovariance());
  EXPECT_FALSE((*read)[1].covariance.has_value());
  ASSERT_TRUE((*read)[2].covariance.has_value());
  EXPECT_EQ(*(*read)[2].covariance, NumberedCovariance());
}

// "# covariance" and `count` entries of the identity's upper triangle, optionally with one entry
// (its index in the line) replaced by `replacement`.
std::string IdentityCovarianceLine(std::size_t count, std::size_t replaced_index = 99,
                                   const std::string& replacement = "") {
  std::string line = "# covariance";
  std::size_t k = 0;
  for (int row = 0; row < 6; ++row) {
    for (int col = row; col < 6; ++col, ++k) {
      if (k == count) return line + "\n";
      line += ' ';
      line += k == replaced_index ? replacement : (row == col ? "1" : "0");
    }
  }
  for (; k < count; ++k) line += " 0";
  return line + "\n";
}

TEST(TumPoses, RejectsMalformedCovarianceLinesWithTheLine) {
  const std::string kPose = "1.0 0 0 0 0 0 0 1\n";
  const std::string kCovariance = IdentityCovarianceLine(21);
  const std::string kCount =
      "expected a covariance line '# covariance c00 c01 ... c55' with the 21 upper-triangular "
      "entries row by row, found ";
  const MalformedCase cases[] = {
      {"20 numbers", kPose + IdentityCovarianceLine(20), "poses.txt:2: " + kCount + "20 numbers"},
      {"22 numbers", kPose + IdentityCovarianceLine(22), "poses.txt:2: " + kCount + "22 numbers"},
      {"no numbers", kPose + "# covariance\n", "poses.txt:2: " + kCount + "0 numbers"},
      {"nan", kPose + IdentityCovarianceLine(21, 3, "nan"),
       "poses.txt:2: expected a finite number for covariance entry c03, found 'nan'"},
      {"inf on the diagonal", kPose + IdentityCovarianceLine(21, 20, "inf"),
       "poses.txt:2: expected a finite number for covariance entry c55, found 'inf'"},
      {"word", kPose + IdentityCovarianceLine(21, 6, "one"),
       "poses.txt:2: expected a number for covariance entry c11, found 'one'"},
      {"negative variance", kPose + IdentityCovarianceLine(21, 0, "-1"),
       "poses.txt:2: expected a positive definite covariance, found smallest eigenvalue -1"},
      // Correlation 2 between unit variances: eigenvalues -1 and 3. Only the upper entry is in
      // the file, so this also shows that it is mirrored (Eigen's LLT reads the lower triangle).
      {"correlation above one", kPose + IdentityCovarianceLine(21, 1, "2"),
       "poses.txt:2: expected a positive definite covariance, found smallest eigenvalue -1"},
      {"singular", kPose + IdentityCovarianceLine(21, 15, "0"),
       "poses.txt:2: expected a positive definite covariance, found smallest eigenvalue 0"},
      {"before any pose", kCovariance + kPose,
       "poses.txt:1: expected a covariance line directly after the pose line it belongs to, "
       "found one before any pose"},
      {"two for one pose", kPose + kCovariance + kCovariance,
       "poses.txt:3: expected one covariance line per pose, found a second one for the pose on "
       "line 1"},
      {"second after a blank line", kPose + kCovariance + "\n" + kCovariance,
       "poses.txt:4: expected one covariance line per pose, found a second one for the pose on "
       "line 1"},
      {"after a blank line", "# header\n" + kPose + "\n" + kCovariance,
       "poses.txt:4: expected a covariance line directly after the pose line it belongs to, "
       "found other lines between it and the pose on line 2"},
      {"after a comment", kPose + "# note\n" + kCovariance,
       "poses.txt:3: expected a covariance line directly after the pose line it belongs to, "
       "found other lines between it and the pose on line 1"},
      {"after a segment marker", kPose + "# segment 1\n" + kCovariance + "2.0 0 0 0 0 0 0 1\n",
       "poses.txt:3: expected a covariance line directly after the pose line it belongs to, "
       "found other lines between it and the pose on line 1"},
  };
  ExpectEachIsAParseError(cases);
}

Matrix6d WithEntry(Matrix6d matrix, int row, int col, double value) {
  matrix(row, col) = value;
  return matrix;
}

TEST(TumPoses, WriterRefusesACovarianceTheReaderWouldReject) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<StampedPose> poses(2);
  poses[0].stamp = Timestamp(10);
  poses[1].stamp = Timestamp(20);
  poses[0].covariance = Matrix6d::Identity();
  const struct {
    const char* name;
    Matrix6d covariance;
    std::string message;
  } cases[] = {
      {"nan", Matrix6d::Identity() * std::nan(""), "pose 1: covariance is not finite"},
      {"inf off the diagonal", WithEntry(Matrix6d::Identity(), 5, 4, kInf),
       "pose 1: covariance is not finite"},
      {"zero", Matrix6d::Zero(),
       "pose 1: covariance is not positive definite (smallest eigenvalue 0)"},
      {"negative", -Matrix6d::Identity(),
       "pose 1: covariance is not positive definite (smallest eigenvalue -1)"},
      {"asymmetric", WithEntry(Matrix6d::Identity(), 0, 1, 0.5),
       "pose 1: covariance is not symmetric (c01 = 0.5, c10 = 0)"},
  };
  for (const auto& c : cases) {
    poses[1].covariance = c.covariance;
    const Result<std::string> text = FormatTumPoses(poses);
    ASSERT_FALSE(text.ok()) << c.name;
    EXPECT_EQ(text.error().code, ErrorCode::kInvalidArgument) << c.name;
    EXPECT_EQ(text.error().message, c.message) << c.name;
  }
  TempFolder folder;
  ASSERT_FALSE(WriteTumPoses(folder.path() / "bad.tum", poses).ok());
  EXPECT_TRUE(folder.Entries().empty());
}

// G P G^T in double is symmetric only to rounding; such a matrix is written as its symmetric
// part, which is what reads back, and the symmetric entries stay bit for bit.
TEST(TumPoses, RoundingLevelAsymmetryIsWrittenAsTheSymmetricPart) {
  std::mt19937_64 random(3);
  const Matrix6d symmetric = RandomCovariance(random);
  Matrix6d covariance = symmetric;
  covariance(4, 2) = std::nextafter(symmetric(4, 2), 1.0);
  covariance(4, 2) = std::nextafter(covariance(4, 2), 1.0);  // two ulps above c24
  std::vector<StampedPose> poses(1);
  poses[0].covariance = covariance;
  const Result<std::string> text = FormatTumPoses(poses);
  ASSERT_TRUE(text.ok()) << text.error().message;
  const Result<std::vector<StampedPose>> read = ReadText(*text);
  ASSERT_TRUE(read.ok()) << read.error().message;
  Matrix6d expected = symmetric;
  expected(2, 4) = expected(4, 2) = std::nextafter(symmetric(4, 2), 1.0);  // the mean, one ulp
  ExpectBitIdentical(expected, *(*read)[0].covariance);
}

}  // namespace
}  // namespace radcal::io
