// ConnectionTable: the connections of one bag by id, from its connection records.
//
// rosbag writes each connection record twice: inside the chunk before the connection's first
// message, and again in the index section at the end. Every copy must agree with the first one
// read (topic, type, md5sum, definition): a bag whose copies contradict each other is damaged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "bag_record.hpp"
#include "radcal/core/result.hpp"
#include "radcal/rosbag/connection.hpp"

namespace radcal::rosbag::internal {

class ConnectionTable {
 public:
  /// Adds the connection of a record (its data read), or checks it against the definition read
  /// before.
  Status Define(const Region& region, const Record& record);

  /// Checks a connection record against the table, which must already hold its connection
  /// (`table_name` says where the table came from, for the error).
  Status Check(const Region& region, const Record& record, const char* table_name) const;

  bool Contains(std::uint32_t id) const { return entries_.contains(id); }
  std::size_t size() const { return entries_.size(); }

  /// The connections ordered by id.
  std::vector<Connection> Connections() const;

 private:
  struct Entry {
    Connection connection;
    std::string defined_at;  // for the error message of a contradicting copy
  };

  static Status Compare(const Entry& before, const Entry& now, std::uint32_t id,
                        const std::string& prefix);

  std::map<std::uint32_t, Entry> entries_;
};

}  // namespace radcal::rosbag::internal
