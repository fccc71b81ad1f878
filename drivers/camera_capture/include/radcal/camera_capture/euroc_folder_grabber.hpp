// EurocFolderGrabber: frames from an image folder in the EuRoC MAV layout.
//
//   DIR/data.csv   "#timestamp [ns],filename" header, then one "<int64 ns>,<file name>" per image
//   DIR/data/      the images, PNG or JPEG (anything cv::imread decodes)
//
// Stamps are the csv's integers, exactly (kDriver, no rounding through seconds). Lines starting
// with
// '#' are comments; blank lines are skipped; a trailing CR (a csv written on Windows) is ignored.
// Each remaining line must be a non-negative integer, a comma and a file name without a path
// separator; anything else is kMalformed, with the file and line number. A listed image that does
// not exist is kMissing, one that cv::imread cannot decode kCorrupt; Grab() then moves on to the
// next entry. Order and monotonicity of the stamps are not judged here: CameraCapture counts a
// stamp that does not advance as late, like for every other source.
//
// Open() reads the whole csv (a few hundred kB for an hour at 20 Hz). A folder that goes away while
// it is read (an unmounted USB disk) is kLost, not a run of missing images: the position is kept,
// so when the capture reopens the folder after it returns, reading continues with the entry that
// was not delivered.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "radcal/camera_capture/frame_grabber.hpp"

namespace radcal::camera_capture {

class EurocFolderGrabber final : public FrameGrabber {
 public:
  explicit EurocFolderGrabber(std::filesystem::path folder);

  std::string Describe() const override;
  bool stamps_on_host_clock() const override { return false; }
  /// Errors: kNotFound (no folder or no data.csv), kIoError (unreadable csv).
  Status Open() override;
  void Close() override;
  GrabOutcome Grab() override;

  /// Entries of the csv read by the last Open(), malformed lines included.
  std::size_t entries() const { return entries_.size(); }

 private:
  struct Entry {
    Timestamp stamp;
    std::string file_name;  // empty when malformed
    std::string problem;    // why the line is malformed, with file and line number
  };

  std::filesystem::path folder_;
  std::vector<Entry> entries_;
  std::size_t next_ = 0;  // kept across Close()/Open(): where a reopened folder continues
  bool open_ = false;
};

}  // namespace radcal::camera_capture
