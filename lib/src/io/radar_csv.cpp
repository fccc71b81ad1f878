#include "radcal/io/radar_csv.hpp"

#include <cmath>
#include <fstream>
#include <memory>
#include <utility>

#include "radcal/io/atomic_file.hpp"
#include "radcal/io/decimal_time.hpp"
#include "text_input.hpp"

namespace radcal::io {

namespace {

constexpr std::size_t kCsvFieldCount = 8;

constexpr const char* kFieldNames[kCsvFieldCount] = {"timestamp_s", "frame",  "x",       "y", "z",
                                                     "doppler",     "snr_db", "noise_db"};

}  // namespace

// The reader keeps one frame in the making: a frame is complete only when the first row of the
// next frame (or the end of the file) is read, so that row is parsed into `next` and waits there.
struct RadarCsvReader::State {
  State(std::istream& in, std::string name) : reader(in), source_name(std::move(name)) {}

  std::unique_ptr<std::ifstream> file;  // set when the reader opened the file itself
  internal::LineReader reader;
  std::string source_name;
  bool header_checked = false;
  bool failed = false;
  std::optional<RadarFrame> pending;  // the frame whose rows are being read
  std::size_t pending_first_line = 0;
  std::vector<std::string_view> fields;

  Status CheckHeader();
  Result<std::optional<RadarFrame>> Next();
};

Status RadarCsvReader::State::CheckHeader() {
  std::string_view line;
  if (!reader.Next(&line)) {
    if (reader.failed()) return internal::ReadErrorAfter(source_name, 0);
    return internal::ParseErrorAt(
        source_name, 1,
        "expected the header '" + std::string(kRadarCsvHeader) + "', found an empty file");
  }
  if (line != kRadarCsvHeader) {
    return internal::ParseErrorAt(source_name, 1,
                                  "expected the header '" + std::string(kRadarCsvHeader) +
                                      "', found " + internal::Quote(line));
  }
  header_checked = true;
  return Status::Ok();
}

Result<std::optional<RadarFrame>> RadarCsvReader::State::Next() {
  if (!header_checked) {
    if (Status header = CheckHeader(); !header.ok()) return header.error();
  }
  std::string_view line;
  while (reader.Next(&line)) {
    const std::size_t line_number = reader.line_number();
    const auto fail = [&](std::string_view message) {
      return internal::ParseErrorAt(source_name, line_number, message);
    };
    if (line.empty()) {
      return fail(
          "expected 8 fields (timestamp_s,frame,x,y,z,doppler,snr_db,noise_db), found an "
          "empty line");
    }
    internal::SplitOn(line, ',', &fields);
    if (fields.size() != kCsvFieldCount) {
      return fail("expected 8 fields (timestamp_s,frame,x,y,z,doppler,snr_db,noise_db), found " +
                  std::to_string(fields.size()));
    }
    Result<Timestamp> stamp = ParseDecimalSeconds(fields[0]);
    if (!stamp.ok()) return fail("timestamp_s: " + stamp.error().message);
    Result<std::uint32_t> frame_number = internal::ParseUint32(fields[1], kFieldNames[1]);
    if (!frame_number.ok()) return fail(frame_number.error().message);
    float values[kCsvFieldCount - 2];
    for (std::size_t k = 2; k < kCsvFieldCount; ++k) {
      Result<float> value = internal::ParseFiniteFloat(fields[k], kFieldNames[k]);
      if (!value.ok()) return fail(value.error().message);
      values[k - 2] = *value;
    }
    const RadarPoint point{values[0], values[1], values[2], values[3], values[4], values[5]};

    if (pending && pending->frame_number == *frame_number) {
      if (pending->stamp != *stamp) {
        return fail("expected timestamp_s " + FormatDecimalSeconds(pending->stamp) +
                    " for every row of frame " + std::to_string(*frame_number) + " (as on line " +
                    std::to_string(pending_first_line) + "), found " +
                    FormatDecimalSeconds(*stamp));
      }
      pending->points.push_back(point);
      continue;
    }
    if (pending && *stamp <= pending->stamp) {
      const bool duplicate = *stamp == pending->stamp;
      return fail(
          "expected frame " + std::to_string(*frame_number) + " to be later than frame " +
          std::to_string(pending->frame_number) + " at " + FormatDecimalSeconds(pending->stamp) +
          " (line " + std::to_string(pending_first_line) + "), found " +
          (duplicate ? "the same time " : "the earlier time ") + FormatDecimalSeconds(*stamp));
    }
    RadarFrame frame;
    frame.stamp = *stamp;
    frame.frame_number = *frame_number;
    frame.points.push_back(point);
    std::optional<RadarFrame> complete = std::move(pending);
    pending = std::move(frame);
    pending_first_line = line_number;
    if (complete) return complete;
  }
  if (reader.failed()) return internal::ReadErrorAfter(source_name, reader.line_number());
  std::optional<RadarFrame> last = std::move(pending);
  pending.reset();
  return last;
}

RadarCsvReader::RadarCsvReader(std::unique_ptr<State> state) : state_(std::move(state)) {}

RadarCsvReader::RadarCsvReader(std::istream& in, std::string_view source_name)
    : state_(std::make_unique<State>(in, std::string(source_name))) {}

RadarCsvReader::RadarCsvReader(RadarCsvReader&&) noexcept = default;
RadarCsvReader& RadarCsvReader::operator=(RadarCsvReader&&) noexcept = default;
RadarCsvReader::~RadarCsvReader() = default;

Result<RadarCsvReader> RadarCsvReader::Open(const std::filesystem::path& path) {
  Result<std::ifstream> opened = internal::OpenForReading(path);
  if (!opened.ok()) return opened.error();
  auto file = std::make_unique<std::ifstream>(std::move(*opened));
  auto state = std::make_unique<State>(*file, path.string());
  state->file = std::move(file);
  if (Status header = state->CheckHeader(); !header.ok()) return header.error();
  return RadarCsvReader(std::move(state));
}

Result<std::optional<RadarFrame>> RadarCsvReader::Next() {
  // A wrong header or a failed stream ends reading for good; a bad row is dropped, and the next
  // call goes on with the row after it.
  if (state_->failed) {
    return Error{ErrorCode::kParseError, state_->source_name + ": reading ended at an error"};
  }
  const bool had_header = state_->header_checked;
  Result<std::optional<RadarFrame>> next = state_->Next();
  if (!next.ok() && ((!had_header && !state_->header_checked) || state_->reader.failed())) {
    state_->failed = true;
  }
  return next;
}

Result<std::vector<RadarFrame>> ReadRadarCsv(std::istream& in, std::string_view source_name) {
  RadarCsvReader reader(in, source_name);
  std::vector<RadarFrame> frames;
  while (true) {
    Result<std::optional<RadarFrame>> next = reader.Next();
    if (!next.ok()) return next.error();
    if (!*next) return frames;
    frames.push_back(std::move(**next));
  }
}

Result<std::vector<RadarFrame>> ReadRadarCsv(const std::filesystem::path& path) {
  Result<std::ifstream> file = internal::OpenForReading(path);
  if (!file.ok()) return file.error();
  return ReadRadarCsv(*file, path.string());
}

Result<std::string> FormatRadarCsv(std::span<const RadarFrame> frames) {
  std::string out(kRadarCsvHeader);
  out += '\n';
  const RadarFrame* previous = nullptr;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const RadarFrame& frame = frames[i];
    if (frame.points.empty()) continue;  // not representable, see radar_csv.hpp
    if (previous != nullptr && frame.stamp <= previous->stamp) {
      return Error{ErrorCode::kInvalidArgument, "frame " + std::to_string(i) + ": timestamp " +
                                                    FormatDecimalSeconds(frame.stamp) +
                                                    " is not after " +
                                                    FormatDecimalSeconds(previous->stamp)};
    }
    // Two consecutive frames with the same counter would read back as one frame.
    if (previous != nullptr && frame.frame_number == previous->frame_number) {
      return Error{ErrorCode::kInvalidArgument, "frame " + std::to_string(i) + ": frame number " +
                                                    std::to_string(frame.frame_number) +
                                                    " repeats the previous frame's number"};
    }
    for (std::size_t p = 0; p < frame.points.size(); ++p) {
      const RadarPoint& point = frame.points[p];
      const float values[] = {point.x_m,         point.y_m,    point.z_m,
                              point.doppler_mps, point.snr_db, point.noise_db};
      for (const float value : values) {
        if (!std::isfinite(value)) {
          return Error{ErrorCode::kInvalidArgument, "frame " + std::to_string(i) + ", point " +
                                                        std::to_string(p) +
                                                        ": value is not finite"};
        }
      }
      AppendDecimalSeconds(out, frame.stamp);
      out += ',';
      out += std::to_string(frame.frame_number);
      for (const float value : values) {
        out += ',';
        internal::AppendShortest(out, value);
      }
      out += '\n';
    }
    previous = &frame;
  }
  return out;
}

Status WriteRadarCsv(const std::filesystem::path& path, std::span<const RadarFrame> frames) {
  Result<std::string> text = FormatRadarCsv(frames);
  if (!text.ok()) {
    return Error{text.error().code, path.string() + ": " + text.error().message};
  }
  return WriteFileAtomically(path, *text);
}

}  // namespace radcal::io
