// libFuzzer entry point: bytes as a bag file in memory -> every message, PointCloud2 ones
// decoded; the same bytes also go straight into the message decoders.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/point_cloud2.hpp"
#include "radcal/rosbag/pose_message.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radcal::rosbag;
  const std::span<const std::uint8_t> bytes(data, size);
  (void)DecodePointCloud2(bytes, radcal::Timestamp(0));
  (void)DecodePoseStamped(bytes, radcal::Timestamp(0));
  (void)DecodeOdometry(bytes, radcal::Timestamp(0));

  // Small limit: a fuzzer input must not spend its time inflating huge chunks.
  BagOptions options;
  options.max_chunk_bytes = 64U << 20;
  radcal::Result<Bag> bag =
      Bag::Parse(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), "fuzz", options);
  if (!bag.ok()) return 0;
  for (const BagMessage& message : bag->Messages(MessageOrder::kTime)) {
    if (message.connection->type == kPointCloud2Type) {
      (void)DecodePointCloud2(message);
    } else if (message.connection->type == kPoseStampedType) {
      (void)DecodePoseStamped(message);
    } else if (message.connection->type == kOdometryType) {
      (void)DecodeOdometry(message);
    }
  }
  return 0;
}
