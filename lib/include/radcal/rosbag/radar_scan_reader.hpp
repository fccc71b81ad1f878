// RadarScanReader: the PointCloud2 radar scans of one bag topic, decoded one at a time.
//
// The scans come in receive-time order (MessageOrder::kTime), read chunk by chunk, so a replay of
// an hour of recording holds about one chunk of the bag and one scan. Two kinds of error come
// out of Next(): a message that does not decode (a bad cloud; reading goes on with the next
// message, so a caller can count it and continue), and damage to the bag (the stream ends
// there: at_end() is true and Next() returns std::nullopt from then on).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/bag_message_reader.hpp"

namespace radcal::rosbag {

class RadarScanReader {
 public:
  /// kNotFound when the bag has no such topic (the message lists the topics it has, and the
  /// bag's damage, which may hide the topic); kInvalidArgument when the topic carries another
  /// type, kUnsupported another definition of PointCloud2.
  static Result<RadarScanReader> Open(const Bag& bag, std::string_view topic);

  /// The next scan, or std::nullopt at the end (see above for errors).
  Result<std::optional<RadarFrame>> Next();

  /// True once the bag has been read to its end or to its damage.
  bool at_end() const { return messages_.at_end(); }
  /// Bag bytes held now (BagMessageReader::buffered_bytes).
  std::size_t buffered_bytes() const { return messages_.buffered_bytes(); }

 private:
  RadarScanReader(std::string source_name, BagMessageReader messages)
      : source_name_(std::move(source_name)), messages_(std::move(messages)) {}

  std::string source_name_;
  BagMessageReader messages_;
};

}  // namespace radcal::rosbag
