// Radar detection CSV: radar frames as a table, one row per detection.
//
//   timestamp_s,frame,x,y,z,doppler,snr_db,noise_db
//   1700000000.050000000,17,0.5,4.25,-0.125,-1.5,18.75,-3
//
// The first line must be exactly the header above. Each further line is one detection of one
// radar frame: timestamp_s (decimal seconds, parsed exactly, decimal_time.hpp), frame (the sensor's
// uint32 frame counter), the position in the radar frame r (m), the Doppler radial velocity (m/s,
// positive = range increasing), SNR and noise (dB). The rows of one frame are consecutive and share
// timestamp_s and frame; a new frame number starts a new RadarFrame.
//
// Consequence of the one-row-per-detection layout: a frame with zero points has no row, so it
// cannot appear in this format. The writer skips such frames; a reader never returns one.
//
// Strictness (the first violation ends reading with `source:line: expected ..., found ...`):
// exact header; 8 comma separated fields, no blanks, no quotes, no empty lines; finite numbers
// only; frame a decimal uint32; the rows of a frame agree on timestamp_s; each new frame is later
// than the previous one (a duplicate time is an error too). A final line without '\n' is read
// normally; one trailing '\r' per line is ignored.
//
// Floats are written with the shortest text that parses back to the same float32 (std::to_chars),
// and read with std::from_chars<float> (correctly rounded), so write -> read is bit-exact.
#pragma once

#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"

namespace radcal::io {

/// The header line, without line terminator.
inline constexpr std::string_view kRadarCsvHeader =
    "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db";

/// Reads a radar CSV file frame by frame, so that a recording of hours never sits in memory. Each
/// problem is returned by Next() as ReadRadarCsv would report it; a caller that stops there is as
/// strict as ReadRadarCsv, one that calls Next() again goes on after the bad row (which is
/// dropped), as a replay that must survive a damaged line does. A wrong header or a read error ends
/// reading.
class RadarCsvReader {
 public:
  /// Opens the file and checks its header. Errors: kNotFound / kIoError, kParseError.
  static Result<RadarCsvReader> Open(const std::filesystem::path& path);
  /// Reads from a stream the caller keeps alive; the header is checked by the first Next().
  RadarCsvReader(std::istream& in, std::string_view source_name);

  RadarCsvReader(RadarCsvReader&&) noexcept;
  RadarCsvReader& operator=(RadarCsvReader&&) noexcept;
  ~RadarCsvReader();

  /// The next frame, std::nullopt at the end of the file, or the first error.
  Result<std::optional<RadarFrame>> Next();

 private:
  struct State;
  explicit RadarCsvReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// Reads a radar CSV file. Errors: kNotFound / kIoError for the file, kParseError for its contents.
Result<std::vector<RadarFrame>> ReadRadarCsv(const std::filesystem::path& path);

/// Reads radar CSV text from a stream; `source_name` names it in error messages.
Result<std::vector<RadarFrame>> ReadRadarCsv(std::istream& in, std::string_view source_name);

/// Formats frames as CSV text (header first). Frames without points are skipped (see above).
/// Fails with kInvalidArgument, naming the frame index, on a non-finite value, on frame times that
/// do not strictly increase, or on two consecutive frames with the same frame number (they would
/// read back as one frame): nothing the reader would reject is written.
Result<std::string> FormatRadarCsv(std::span<const RadarFrame> frames);

/// FormatRadarCsv, then WriteFileAtomically.
Status WriteRadarCsv(const std::filesystem::path& path, std::span<const RadarFrame> frames);

}  // namespace radcal::io
