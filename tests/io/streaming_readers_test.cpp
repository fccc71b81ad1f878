// The streaming readers (RadarCsvReader, TumPoseReader, CandumpReader): the same frames, poses and
// records as the whole-file readers, and a replay that goes on after a damaged line.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "radcal/io/candump.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"

namespace radcal::io {
namespace {

constexpr const char* kCsv =
    "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n"
    "1700000000.050000000,17,0.5,4.25,-0.125,-1.5,18.75,-3\n"
    "1700000000.050000000,17,1e-3,2,0,0.25,30.5,12\n"
    "1700000000.100000000,18,-3.5,7.125,1.5,-0.75,9.5,8\n"
    "1700000000.150000000,19,1,2,3,4,5,6\n";

TEST(RadarCsvReaderTest, ReadsTheFramesTheWholeFileReaderReads) {
  std::istringstream whole_input(kCsv);
  auto whole = ReadRadarCsv(whole_input, "whole.csv");
  ASSERT_TRUE(whole.ok()) << whole.error().ToString();
  ASSERT_EQ(whole->size(), 3u);

  std::istringstream input(kCsv);
  RadarCsvReader reader(input, "streamed.csv");
  for (const RadarFrame& expected : *whole) {
    auto frame = reader.Next();
    ASSERT_TRUE(frame.ok()) << frame.error().ToString();
    ASSERT_TRUE(frame->has_value());
    EXPECT_EQ(**frame, expected);
  }
  auto end = reader.Next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

TEST(RadarCsvReaderTest, ABadRowIsReportedWithItsLineAndReadingGoesOn) {
  const std::string text =
      "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n"
      "1700000000.050000000,17,0.5,4.25,-0.125,-1.5,18.75,-3\n"
      "1700000000.050000000,17,nan,2,0,0.25,30.5,12\n"
      "1700000000.100000000,18,-3.5,7.125,1.5,-0.75,9.5,8\n";
  std::istringstream input(text);
  RadarCsvReader reader(input, "damaged.csv");
  auto bad = reader.Next();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("damaged.csv:3:"), std::string::npos) << bad.error().message;
  auto first = reader.Next();
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((*first)->frame_number, 17u);
  EXPECT_EQ((*first)->points.size(), 1u);  // the bad row is dropped, its frame kept
  auto second = reader.Next();
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((*second)->frame_number, 18u);

  // The whole-file reader stops at the same problem.
  std::istringstream strict_input(text);
  EXPECT_FALSE(ReadRadarCsv(strict_input, "damaged.csv").ok());
}

TEST(RadarCsvReaderTest, AWrongHeaderEndsReading) {
  std::istringstream input("time,frame\n1,2\n");
  RadarCsvReader reader(input, "wrong.csv");
  EXPECT_FALSE(reader.Next().ok());
  EXPECT_FALSE(reader.Next().ok());
}

TEST(TumPoseReaderTest, KeepsCovarianceAndSegmentLinesWithTheirPoses) {
  const std::string text =
      "# segment 0\n"
      "1700000000.000000000 1 2 3 0 0 0 1\n"
      "# covariance 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n"
      "# segment 4\n"
      "1700000000.033333333 0 0 0 0 0 0 1\n";
  std::istringstream whole_input(text);
  auto whole = ReadTumPoses(whole_input, "whole.tum");
  ASSERT_TRUE(whole.ok()) << whole.error().ToString();
  std::istringstream input(text);
  TumPoseReader reader(input, "streamed.tum");
  for (const StampedPose& expected : *whole) {
    auto pose = reader.Next();
    ASSERT_TRUE(pose.ok() && pose->has_value());
    EXPECT_EQ((*pose)->stamp, expected.stamp);
    EXPECT_EQ((*pose)->segment, expected.segment);
    EXPECT_EQ((*pose)->covariance.has_value(), expected.covariance.has_value());
  }
  ASSERT_TRUE((*whole)[0].covariance.has_value());
  EXPECT_EQ((*whole)[1].segment, 4u);
  auto end = reader.Next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

TEST(TumPoseReaderTest, BackwardsAndNonFinitePosesAreReportedAndSkipped) {
  const std::string text =
      "1700000000.000000000 0 0 0 0 0 0 1\n"
      "1700000000.100000000 0 0 nan 0 0 0 1\n"
      "1699999999.000000000 0 0 0 0 0 0 1\n"
      "1700000000.200000000 1 0 0 0 0 0 1\n";
  std::istringstream input(text);
  TumPoseReader reader(input, "faulty.tum");
  int errors = 0;
  std::vector<Timestamp> stamps;
  while (true) {
    auto pose = reader.Next();
    if (!pose.ok()) {
      ++errors;
      continue;
    }
    if (!*pose) break;
    stamps.push_back((*pose)->stamp);
  }
  EXPECT_EQ(errors, 2);
  ASSERT_EQ(stamps.size(), 2u);
  EXPECT_EQ(stamps[1], Timestamp(1'700'000'000'200'000'000));
}

TEST(CandumpReaderTest, ReadsRecordsCountsCommentsAndGoesOnAfterABadLine) {
  const std::string text =
      "# a comment\n"
      "(1700000000.000100) can0 000000C1##1" +
      std::string(96, '0') +
      "\n"
      "(1700000000.000200) can0 not-a-frame\n"
      "(1700000000.000300) can0 123#DEADBEEF\n";
  std::istringstream input(text);
  CandumpReader reader(input, "drive.log");
  auto first = reader.Next();
  ASSERT_TRUE(first.ok() && first->has_value()) << (first.ok() ? "" : first.error().message);
  auto bad = reader.Next();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("drive.log:3:"), std::string::npos) << bad.error().message;
  auto third = reader.Next();
  ASSERT_TRUE(third.ok() && third->has_value());
  EXPECT_EQ((*third)->frame.id, 0x123u);
  auto end = reader.Next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
  EXPECT_EQ(reader.comment_lines(), 1u);
}

}  // namespace
}  // namespace radcal::io
