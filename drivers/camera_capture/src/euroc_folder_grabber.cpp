#include "radcal/camera_capture/euroc_folder_grabber.hpp"

#include <cassert>
#include <charconv>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string_view>
#include <system_error>
#include <utility>

namespace radcal::camera_capture {
namespace {

std::string_view Trim(std::string_view text) {
  const auto not_space = [](char c) { return c != ' ' && c != '\t' && c != '\r'; };
  while (!text.empty() && !not_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && !not_space(text.back())) text.remove_suffix(1);
  return text;
}

/// Parses "<ns>,<file name>"; the reason is empty when the line is good.
std::string ParseLine(std::string_view line, Timestamp* stamp, std::string* file_name) {
  const std::size_t comma = line.find(',');
  if (comma == std::string_view::npos) return "expected '<timestamp ns>,<file name>', no comma";
  const std::string_view stamp_text = Trim(line.substr(0, comma));
  const std::string_view name = Trim(line.substr(comma + 1));
  std::int64_t ns = 0;
  const auto [end, ec] =
      std::from_chars(stamp_text.data(), stamp_text.data() + stamp_text.size(), ns);
  if (stamp_text.empty() || ec != std::errc() || end != stamp_text.data() + stamp_text.size()) {
    return "timestamp '" + std::string(stamp_text) + "' is not an integer number of nanoseconds";
  }
  if (ns < 0) return "timestamp " + std::to_string(ns) + " is negative";
  if (name.empty()) return "file name is empty";
  if (name.find('/') != std::string_view::npos || name.find(',') != std::string_view::npos ||
      name == "." || name == "..") {
    return "file name '" + std::string(name) + "' is not a plain file name";
  }
  *stamp = Timestamp(ns);
  *file_name = std::string(name);
  return {};
}

bool Exists(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

}  // namespace

EurocFolderGrabber::EurocFolderGrabber(std::filesystem::path folder) : folder_(std::move(folder)) {}

std::string EurocFolderGrabber::Describe() const {
  return "EuRoC image folder " + folder_.string();
}

Status EurocFolderGrabber::Open() {
  open_ = false;
  const std::filesystem::path csv = folder_ / "data.csv";
  if (!Exists(csv)) return Error{ErrorCode::kNotFound, csv.string() + ": no such file"};
  std::ifstream in(csv);
  if (!in) return Error{ErrorCode::kIoError, csv.string() + ": cannot open for reading"};
  std::vector<Entry> entries;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::string_view text = Trim(line);
    if (text.empty() || text.front() == '#') continue;
    Entry entry;
    const std::string why = ParseLine(text, &entry.stamp, &entry.file_name);
    if (!why.empty()) {
      entry.file_name.clear();
      entry.problem = csv.string() + ":" + std::to_string(number) + ": " + why;
    }
    entries.push_back(std::move(entry));
  }
  if (in.bad()) return Error{ErrorCode::kIoError, csv.string() + ": read failed"};
  // A reopened folder may list more images than before (a recording that was still growing);
  // the position stays where it was.
  entries_ = std::move(entries);
  open_ = true;
  return Status::Ok();
}

void EurocFolderGrabber::Close() {
  open_ = false;
}

GrabOutcome EurocFolderGrabber::Grab() {
  assert(open_);
  GrabOutcome outcome;
  if (next_ >= entries_.size()) {
    outcome.status = GrabStatus::kEndOfStream;
    outcome.detail = Describe() + ": all " + std::to_string(entries_.size()) + " entries read";
    return outcome;
  }
  const Entry& entry = entries_[next_];
  if (!entry.problem.empty()) {
    ++next_;
    outcome.status = GrabStatus::kMalformed;
    outcome.detail = entry.problem;
    return outcome;
  }
  const std::filesystem::path image_path = folder_ / "data" / entry.file_name;
  if (!Exists(image_path)) {
    if (!Exists(folder_ / "data")) {
      // The whole folder went away: the entry stays next, for when it is back.
      outcome.status = GrabStatus::kLost;
      outcome.detail = Describe() + ": the image folder is gone";
      return outcome;
    }
    ++next_;
    outcome.status = GrabStatus::kMissing;
    outcome.detail = image_path.string() + ": listed at " + std::to_string(entry.stamp.ns()) +
                     " ns but no such file";
    return outcome;
  }
  ++next_;
  // IMREAD_ANYCOLOR keeps a gray image gray and reads colour as BGR, always 8 bits per channel.
  outcome.image = cv::imread(image_path.string(), cv::IMREAD_ANYCOLOR);
  if (outcome.image.empty()) {
    outcome.status = GrabStatus::kCorrupt;
    outcome.detail = image_path.string() + ": cannot be decoded as an image";
    return outcome;
  }
  outcome.status = GrabStatus::kFrame;
  outcome.stamp = entry.stamp;
  outcome.stamp_source = StampSource::kDriver;
  return outcome;
}

}  // namespace radcal::camera_capture
