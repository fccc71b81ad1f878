// Replay as a stream: a damaged line costs that line only, and a stop request ends a replay early.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <string>

#include "radcal/replay/radar_log.hpp"
#include "temp_folder.hpp"

namespace radcal::replay {
namespace {

std::string CsvOfFrames(int count, int damaged_frame) {
  std::string text = "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n";
  for (int k = 0; k < count; ++k) {
    const std::string stamp = "1700000000." + std::to_string(100 + k) + "000000";
    const std::string x = k == damaged_frame ? "nan" : "0.5";
    text += stamp + "," + std::to_string(k) + "," + x + ",4,0,-1,20,3\n";
  }
  return text;
}

TEST(RadarLogStreamingTest, ADamagedCsvRowIsCountedAndTheOtherFramesAreDelivered) {
  radcal::testing::TempFolder folder;
  const auto path = folder.path() / "radar.csv";
  std::ofstream(path) << CsvOfFrames(10, 4);
  std::vector<std::uint32_t> numbers;
  auto summary =
      ReplayRadarLog(path, {}, [&](RadarFrame&& frame) { numbers.push_back(frame.frame_number); });
  ASSERT_TRUE(summary.ok()) << summary.error().ToString();
  EXPECT_EQ(summary->frames, 9u);
  EXPECT_EQ(summary->bad_records, 1u);
  EXPECT_NE(summary->first_bad_record.find("radar.csv:6:"), std::string::npos)
      << summary->first_bad_record;
  ASSERT_EQ(numbers.size(), 9u);
  EXPECT_EQ(numbers[4], 5u);
}

TEST(RadarLogStreamingTest, AStopRequestEndsTheReplayAtTheNextFrame) {
  radcal::testing::TempFolder folder;
  const auto path = folder.path() / "radar.csv";
  std::ofstream(path) << CsvOfFrames(50, -1);
  std::atomic<bool> stop{false};
  RadarLogOptions options;
  options.stop_requested = &stop;
  std::uint64_t delivered = 0;
  auto summary = ReplayRadarLog(path, options, [&](RadarFrame&&) {
    if (++delivered == 3) stop = true;
  });
  ASSERT_TRUE(summary.ok()) << summary.error().ToString();
  EXPECT_EQ(delivered, 3u);
  EXPECT_EQ(summary->frames, 3u);
}

}  // namespace
}  // namespace radcal::replay
