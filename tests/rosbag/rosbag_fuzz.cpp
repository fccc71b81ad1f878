// libFuzzer entry point: bytes as a bag file in memory -> every message streamed in time order
// to the end or to the damage, PointCloud2 and pose ones decoded; the same bytes also go
// straight into the message decoders.
#include <cstddef>
#include <cstdint>
#include <optional>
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
  BagMessageReader reader = bag->Read(MessageOrder::kTime);
  while (true) {
    radcal::Result<std::optional<BagMessage>> next = reader.Next();
    if (!next.ok() || !*next) return 0;
    const BagMessage& message = **next;
    if (message.connection->type == kPointCloud2Type) {
      (void)DecodePointCloud2(message);
    } else if (message.connection->type == kPoseStampedType) {
      (void)DecodePoseStamped(message);
    } else if (message.connection->type == kOdometryType) {
      (void)DecodeOdometry(message);
    }
  }
}
