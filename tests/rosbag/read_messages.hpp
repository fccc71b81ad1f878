// Reads a bag's messages to the end into owned copies, for tests that look at all of them at
// once (a BagMessage's data is valid only until the reader's next message).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/bag_message.hpp"
#include "radcal/rosbag/bag_message_reader.hpp"

namespace radcal::rosbag::testing {

struct OwnedMessage {
  const Connection* connection = nullptr;
  Timestamp receive_time;
  std::vector<std::uint8_t> data;
  std::uint64_t chunk_offset = 0;
  std::uint64_t offset_in_chunk = 0;

  /// A view for the decoders, valid while this copy lives.
  BagMessage view() const {
    return {connection, receive_time, data, chunk_offset, offset_in_chunk};
  }
};

struct ReadOutcome {
  std::vector<OwnedMessage> messages;
  /// The error that ended the stream, if one did.
  std::optional<Error> error;
};

inline ReadOutcome ReadMessages(const Bag& bag, MessageOrder order,
                                const std::vector<std::string>& topics = {}) {
  ReadOutcome outcome;
  BagMessageReader reader = bag.Read(order, topics);
  while (true) {
    Result<std::optional<BagMessage>> message = reader.Next();
    if (!message.ok()) {
      outcome.error = message.error();
      return outcome;
    }
    if (!*message) return outcome;
    const BagMessage& m = **message;
    outcome.messages.push_back({m.connection, m.receive_time,
                                std::vector<std::uint8_t>(m.data.begin(), m.data.end()),
                                m.chunk_offset, m.offset_in_chunk});
  }
}

/// The messages of a bag that must read without error.
inline std::vector<OwnedMessage> AllMessages(const Bag& bag, MessageOrder order,
                                             const std::vector<std::string>& topics = {}) {
  ReadOutcome outcome = ReadMessages(bag, order, topics);
  EXPECT_FALSE(outcome.error) << outcome.error->ToString();
  return std::move(outcome.messages);
}

}  // namespace radcal::rosbag::testing
