#include "radcal/io/radar_csv.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "temp_folder.hpp"

namespace radcal::io {
namespace {

using testing::TempFolder;

Result<std::vector<RadarFrame>> ReadText(const std::string& text) {
  std::istringstream in(text);
  return ReadRadarCsv(in, "radar.csv");
}

std::vector<float> AllFields(const RadarPoint& p) {
  return {p.x_m, p.y_m, p.z_m, p.doppler_mps, p.snr_db, p.noise_db};
}

std::vector<RadarFrame> RandomFrames(std::size_t count) {
  std::mt19937 random(3);
  std::normal_distribution<float> gauss(0.0f, 10.0f);
  std::uniform_int_distribution<int> points_per_frame(1, 40);
  std::vector<RadarFrame> frames;
  std::int64_t t_ns = 1'700'000'000'123'456'789;
  for (std::size_t i = 0; i < count; ++i) {
    RadarFrame frame;
    frame.stamp = Timestamp(t_ns);
    frame.frame_number = 4'294'967'290U + static_cast<std::uint32_t>(i);  // wraps at 2^32
    t_ns += 33'333'333;
    const int n = points_per_frame(random);
    for (int k = 0; k < n; ++k) {
      frame.points.push_back(RadarPoint{gauss(random), gauss(random), gauss(random), gauss(random),
                                        gauss(random), gauss(random)});
    }
    frames.push_back(frame);
  }
  // Floats that need all 9 significant digits or sit at the ends of the float range.
  frames[0].points[0] = RadarPoint{0.1f,
                                   1.0f / 3.0f,
                                   std::numeric_limits<float>::denorm_min(),
                                   std::numeric_limits<float>::max(),
                                   std::numeric_limits<float>::lowest(),
                                   -0.0f};
  frames[1].points[0].x_m = std::numeric_limits<float>::min();
  return frames;
}

TEST(RadarCsv, WriteThenReadIsBitExact) {
  TempFolder folder;
  const auto path = folder.path() / "radar.csv";
  const std::vector<RadarFrame> frames = RandomFrames(200);
  ASSERT_TRUE(WriteRadarCsv(path, frames).ok());
  const Result<std::vector<RadarFrame>> read = ReadRadarCsv(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ((*read)[i].stamp.ns(), frames[i].stamp.ns());
    EXPECT_EQ((*read)[i].frame_number, frames[i].frame_number);
    ASSERT_EQ((*read)[i].points.size(), frames[i].points.size());
    for (std::size_t p = 0; p < frames[i].points.size(); ++p) {
      const std::vector<float> expected = AllFields(frames[i].points[p]);
      const std::vector<float> actual = AllFields((*read)[i].points[p]);
      for (std::size_t k = 0; k < expected.size(); ++k) {
        // Bit patterns, so that -0.0 vs 0.0 would count as a difference too.
        EXPECT_EQ(std::bit_cast<std::uint32_t>(expected[k]),
                  std::bit_cast<std::uint32_t>(actual[k]))
            << "point " << p << " field " << k << ": " << expected[k] << " vs " << actual[k];
      }
    }
  }
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"radar.csv"}));
}

TEST(RadarCsv, WritesTheDocumentedLayoutAndSkipsEmptyFrames) {
  std::vector<RadarFrame> frames(3);
  frames[0].stamp = Timestamp(1'700'000'000'050'000'000);
  frames[0].frame_number = 17;
  frames[0].points = {RadarPoint{0.5f, 4.25f, -0.125f, -1.5f, 18.75f, -3.0f},
                      RadarPoint{0.1f, 1.0f, 2.0f, 0.0f, 10.0f, 1e-7f}};
  frames[1].stamp = Timestamp(1'700'000'000'100'000'000);
  frames[1].frame_number = 18;  // no detections: cannot be written
  frames[2].stamp = Timestamp(1'700'000'000'150'000'000);
  frames[2].frame_number = 19;
  frames[2].points = {RadarPoint{1, 2, 3, 4, 5, 6}};
  const Result<std::string> text = FormatRadarCsv(frames);
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text,
            "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n"
            "1700000000.050000000,17,0.5,4.25,-0.125,-1.5,18.75,-3\n"
            "1700000000.050000000,17,0.1,1,2,0,10,1e-07\n"
            "1700000000.150000000,19,1,2,3,4,5,6\n");
  const Result<std::vector<RadarFrame>> read = ReadText(*text);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 2u);
  EXPECT_EQ((*read)[0], frames[0]);
  EXPECT_EQ((*read)[1], frames[2]);
}

TEST(RadarCsv, HeaderOnlyIsZeroFramesAndLastLineNeedsNoNewline) {
  Result<std::vector<RadarFrame>> read =
      ReadText("timestamp_s,frame,x,y,z,doppler,snr_db,noise_db");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_TRUE(read->empty());
  read = ReadText(
      "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\r\n"
      "1.5,4294967295,1,2,3,4,5,6\r\n"
      "1.5,4294967295,+1,2e0,3.,-4,5,6");
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 1u);
  EXPECT_EQ((*read)[0].frame_number, 4'294'967'295U);
  ASSERT_EQ((*read)[0].points.size(), 2u);
  EXPECT_EQ((*read)[0].points[1], (RadarPoint{1, 2, 3, -4, 5, 6}));
}

TEST(RadarCsv, RejectsMalformedInputWithLineAndExpectedVersusFound) {
  const std::string header = "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n";
  const std::string row = "1.0,7,1,2,3,4,5,6\n";
  const std::string fields = "expected 8 fields (timestamp_s,frame,x,y,z,doppler,snr_db,noise_db)";
  const struct {
    const char* name;
    std::string text;
    std::string message;
  } cases[] = {
      {"empty file", "",
       "radar.csv:1: expected the header 'timestamp_s,frame,x,y,z,doppler,snr_db,noise_db', found "
       "an empty file"},
      {"wrong header", "timestamp,frame,x,y,z,doppler,snr,noise\n" + row,
       "radar.csv:1: expected the header 'timestamp_s,frame,x,y,z,doppler,snr_db,noise_db', found "
       "'timestamp,frame,x,y,z,doppler,snr,noise'"},
      {"header with blanks", "timestamp_s, frame,x,y,z,doppler,snr_db,noise_db\n",
       "radar.csv:1: expected the header 'timestamp_s,frame,x,y,z,doppler,snr_db,noise_db', found "
       "'timestamp_s, frame,x,y,z,doppler,snr_db,...'"},
      {"seven fields", header + row + "1.0,7,1,2,3,4,5\n", "radar.csv:3: " + fields + ", found 7"},
      {"nine fields", header + "1.0,7,1,2,3,4,5,6,7\n", "radar.csv:2: " + fields + ", found 9"},
      {"empty line", header + row + "\n" + row, "radar.csv:3: " + fields + ", found an empty line"},
      {"non-numeric", header + "1.0,7,abc,2,3,4,5,6\n",
       "radar.csv:2: expected a number for x, found 'abc'"},
      {"empty field", header + "1.0,7,1,,3,4,5,6\n",
       "radar.csv:2: expected a number for y, found an empty field"},
      {"blank in field", header + "1.0,7,1,2, 3,4,5,6\n",
       "radar.csv:2: expected a number for z, found ' 3'"},
      {"nan", header + "1.0,7,1,2,3,nan,5,6\n",
       "radar.csv:2: expected a finite number for doppler, found 'nan'"},
      {"inf", header + "1.0,7,1,2,3,4,-inf,6\n",
       "radar.csv:2: expected a finite number for snr_db, found '-inf'"},
      {"beyond float", header + "1.0,7,1,2,3,4,5,1e39\n",
       "radar.csv:2: expected a number within float range for noise_db, found '1e39'"},
      {"negative frame", header + "1.0,-1,1,2,3,4,5,6\n",
       "radar.csv:2: expected an unsigned integer for frame, found '-1'"},
      {"fractional frame", header + "1.0,7.5,1,2,3,4,5,6\n",
       "radar.csv:2: expected an unsigned integer for frame, found '7.5'"},
      {"frame beyond uint32", header + "1.0,4294967296,1,2,3,4,5,6\n",
       "radar.csv:2: expected an unsigned integer below 2^32 for frame, found '4294967296'"},
      {"exponent time", header + "1e9,7,1,2,3,4,5,6\n",
       "radar.csv:2: timestamp_s: expected decimal seconds like 1700000000.123456789 (optional "
       "sign, digits, optional point and up to 9 fractional digits, no exponent), found '1e9'"},
      {"rows of a frame disagree", header + row + "1.000000001,7,1,2,3,4,5,6\n",
       "radar.csv:3: expected timestamp_s 1.000000000 for every row of frame 7 (as on line 2), "
       "found 1.000000001"},
      {"time backwards", header + "2.0,7,1,2,3,4,5,6\n2.0,7,1,2,3,4,5,6\n1.0,8,1,2,3,4,5,6\n",
       "radar.csv:4: expected frame 8 to be later than frame 7 at 2.000000000 (line 2), found the "
       "earlier time 1.000000000"},
      {"duplicate time", header + row + "1.0,8,1,2,3,4,5,6\n",
       "radar.csv:3: expected frame 8 to be later than frame 7 at 1.000000000 (line 2), found the "
       "same time 1.000000000"},
      {"truncated last line", header + row + "2.0,8,1,2", "radar.csv:3: " + fields + ", found 4"},
  };
  for (const auto& c : cases) {
    const Result<std::vector<RadarFrame>> read = ReadText(c.text);
    ASSERT_FALSE(read.ok()) << c.name;
    EXPECT_EQ(read.error().code, ErrorCode::kParseError) << c.name;
    EXPECT_EQ(read.error().message, c.message) << c.name;
  }
}

TEST(RadarCsv, WriterRefusesWhatTheReaderWouldReject) {
  std::vector<RadarFrame> frames(2);
  frames[0].stamp = Timestamp(2);
  frames[0].frame_number = 1;
  frames[0].points.resize(1);
  frames[1].stamp = Timestamp(1);
  frames[1].frame_number = 2;
  frames[1].points.resize(1);
  Result<std::string> text = FormatRadarCsv(frames);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(text.error().message, "frame 1: timestamp 0.000000001 is not after 0.000000002");

  frames[1].stamp = Timestamp(3);
  frames[1].frame_number = 1;
  text = FormatRadarCsv(frames);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, "frame 1: frame number 1 repeats the previous frame's number");

  frames[1].frame_number = 2;
  frames[1].points[0].snr_db = std::numeric_limits<float>::quiet_NaN();
  text = FormatRadarCsv(frames);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, "frame 1, point 0: value is not finite");
}

}  // namespace
}  // namespace radcal::io
