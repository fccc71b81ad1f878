#include "connection_table.hpp"

#include <utility>

namespace radcal::rosbag::internal {
namespace {

struct ParsedConnection {
  std::uint32_t id = 0;
  Connection connection;
  std::string prefix;  // "source: byte N: connection: ", for errors about the record
};

Result<ParsedConnection> ParseConnection(const Region& region, const Record& record) {
  const FieldReader header(region, record, record.fields, "connection");
  Result<std::uint32_t> conn = header.U32("conn");
  if (!conn.ok()) return conn.error();
  Result<std::string> topic = header.Text("topic");
  if (!topic.ok()) return topic.error();

  Result<std::vector<Field>> data_fields =
      ParseFields(region, record.data, record.data_offset, "connection data");
  if (!data_fields.ok()) return data_fields.error();
  const FieldReader data(region, record, *data_fields, "connection data");
  ParsedConnection parsed;
  parsed.id = *conn;
  parsed.prefix = header.Prefix();
  parsed.connection.id = *conn;
  parsed.connection.topic = std::move(*topic);
  Result<std::string> type = data.Text("type");
  if (!type.ok()) return type.error();
  Result<std::string> md5sum = data.Text("md5sum");
  if (!md5sum.ok()) return md5sum.error();
  Result<std::string> definition = data.Text("message_definition");
  if (!definition.ok()) return definition.error();
  parsed.connection.type = std::move(*type);
  parsed.connection.md5sum = std::move(*md5sum);
  parsed.connection.message_definition = std::move(*definition);
  if (const Field* callerid = FindField(*data_fields, "callerid")) {
    parsed.connection.callerid = std::string(AsText(callerid->value));
  }
  if (const Field* latching = FindField(*data_fields, "latching")) {
    const std::string_view value = AsText(latching->value);
    if (value != "0" && value != "1") {
      return ParseFailure(data.Prefix() + "expected latching=0 or latching=1, found latching=" +
                          Escape(AsText(latching->value)));
    }
    parsed.connection.latching = value == "1";
  }
  return parsed;
}

}  // namespace

Status ConnectionTable::Define(const Region& region, const Record& record) {
  Result<ParsedConnection> parsed = ParseConnection(region, record);
  if (!parsed.ok()) return parsed.error();
  Entry entry{std::move(parsed->connection), region.Where(record.offset)};
  const auto existing = entries_.find(parsed->id);
  if (existing == entries_.end()) {
    entries_.emplace(parsed->id, std::move(entry));
    return Status::Ok();
  }
  return Compare(existing->second, entry, parsed->id, parsed->prefix);
}

Status ConnectionTable::Check(const Region& region, const Record& record,
                              const char* table_name) const {
  Result<ParsedConnection> parsed = ParseConnection(region, record);
  if (!parsed.ok()) return parsed.error();
  const auto existing = entries_.find(parsed->id);
  if (existing == entries_.end()) {
    return ParseFailure(parsed->prefix + "connection " + std::to_string(parsed->id) + " (" +
                        parsed->connection.topic + ") is missing from " + table_name);
  }
  const Entry entry{std::move(parsed->connection), region.Where(record.offset)};
  return Compare(existing->second, entry, parsed->id, parsed->prefix);
}

Status ConnectionTable::Compare(const Entry& before, const Entry& now, std::uint32_t id,
                                const std::string& prefix) {
  const Connection& a = before.connection;
  const Connection& b = now.connection;
  if (a.topic != b.topic || a.type != b.type || a.md5sum != b.md5sum ||
      a.message_definition != b.message_definition) {
    return ParseFailure(prefix + "connection " + std::to_string(id) + " (" + b.topic + ", " +
                        b.type + ") contradicts its earlier definition (" + a.topic + ", " +
                        a.type + ") at " + before.defined_at);
  }
  return Status::Ok();
}

std::vector<Connection> ConnectionTable::Connections() const {
  std::vector<Connection> connections;
  connections.reserve(entries_.size());
  for (const auto& [id, entry] : entries_) connections.push_back(entry.connection);
  return connections;
}

}  // namespace radcal::rosbag::internal
