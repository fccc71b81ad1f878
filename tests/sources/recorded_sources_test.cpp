// Recorded inputs behind the source interface: every item in order and then kEnded, damaged lines
// counted, and a stop that ends a replay in the middle of a file.
#include "radcal/sources/recorded_sources.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

#include "temp_folder.hpp"

namespace radcal::sources {
namespace {

using namespace std::chrono_literals;

void WriteCsv(const std::filesystem::path& path, int frames) {
  std::ofstream out(path);
  out << "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n";
  for (int k = 0; k < frames; ++k) {
    out << 1000 + k << ".05," << k << ",0.5,4,0,-1,20,3\n";
  }
}

TEST(RecordedSourcesTest, ARadarLogDeliversEveryFrameInOrderThenEnds) {
  radcal::testing::TempFolder folder;
  WriteCsv(folder.path() / "radar.csv", 600);  // more than the queue holds
  auto source = OpenRadarLogSource(folder.path() / "radar.csv", {}, 16);
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  RadarFrame frame;
  std::uint32_t expected = 0;
  while (true) {
    const NextResult next = (*source)->Next(10s, &frame);
    if (next == NextResult::kEnded) break;
    ASSERT_EQ(next, NextResult::kItem);
    EXPECT_EQ(frame.frame_number, expected++);
  }
  EXPECT_EQ(expected, 600u);
  const SourceHealth health = (*source)->Health();
  EXPECT_TRUE(health.ended);
  EXPECT_EQ(health.end_reason, "end of file");
  EXPECT_EQ(health.delivered, 600u);
  EXPECT_EQ(health.dropped, 0u);
  EXPECT_NE(health.description.find("(csv)"), std::string::npos);
}

TEST(RecordedSourcesTest, StopEndsAReplayInTheMiddleOfItsFile) {
  radcal::testing::TempFolder folder;
  WriteCsv(folder.path() / "radar.csv", 5000);
  auto source = OpenRadarLogSource(folder.path() / "radar.csv", {}, 4);
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  RadarFrame frame;
  ASSERT_EQ((*source)->Next(10s, &frame), NextResult::kItem);
  (*source)->Stop();  // the producer waits for room in the full queue: Stop must wake it
  int after_stop = 0;
  while ((*source)->Next(0ms, &frame) == NextResult::kItem) ++after_stop;
  EXPECT_LE(after_stop, 4);
  EXPECT_EQ((*source)->Next(0ms, &frame), NextResult::kEnded);
  EXPECT_EQ((*source)->Health().end_reason, "stopped");
}

TEST(RecordedSourcesTest, AnUnreadableRadarLogIsAnErrorAtOpen) {
  radcal::testing::TempFolder folder;
  EXPECT_FALSE(OpenRadarLogSource(folder.path() / "missing.log", {}).ok());
  std::ofstream(folder.path() / "noise.bin") << "not a radar log";
  EXPECT_FALSE(OpenRadarLogSource(folder.path() / "noise.bin", {}).ok());
}

TEST(RecordedSourcesTest, ATumFileSkipsAndCountsItsBadLines) {
  radcal::testing::TempFolder folder;
  std::ofstream(folder.path() / "poses.tum") << "1.0 0 0 0 0 0 0 1\n"
                                                "1.1 0 0 nan 0 0 0 1\n"
                                                "0.5 0 0 0 0 0 0 1\n"
                                                "1.2 0 0 0 0 0 0 1\n";
  auto source = OpenTumPoseSource(folder.path() / "poses.tum");
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  StampedPose pose;
  std::vector<Timestamp> stamps;
  while ((*source)->Next(10s, &pose) == NextResult::kItem) stamps.push_back(pose.stamp);
  ASSERT_EQ(stamps.size(), 2u);
  EXPECT_EQ(stamps[1], Timestamp(1'200'000'000));
  const SourceHealth health = (*source)->Health();
  EXPECT_EQ(health.errors.at("bad_lines"), 2u);
  EXPECT_EQ(health.end_reason, "end of file");
}

}  // namespace
}  // namespace radcal::sources
