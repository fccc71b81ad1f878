#include "exact_time_json.hpp"

#include <cassert>
#include <cstddef>
#include <utility>
#include <vector>

#include "radcal/io/decimal_time.hpp"

namespace radcal::state::internal {
namespace {

using nlohmann::json;

/// Builds the document like nlohmann's own parser and keeps the text of one top-level number.
class DocumentWithNumberText final : public nlohmann::json_sax<json> {
 public:
  explicit DocumentWithNumberText(std::string_view key) : key_(key) {}

  JsonWithTime& result() { return result_; }
  const std::string& error() const { return error_; }

  bool null() override { return Scalar(nullptr, {}); }
  bool boolean(bool value) override { return Scalar(value, {}); }
  bool number_integer(number_integer_t value) override {
    return Scalar(value, std::to_string(value));
  }
  bool number_unsigned(number_unsigned_t value) override {
    return Scalar(value, std::to_string(value));
  }
  bool number_float(number_float_t value, const string_t& text) override {
    return Scalar(value, text);
  }
  bool string(string_t& value) override { return Scalar(std::move(value), {}); }
  bool binary(binary_t& value) override { return Scalar(json::binary(std::move(value)), {}); }
  bool start_object(std::size_t) override { return Open(json::value_t::object); }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(json::value_t::array); }
  bool end_array() override { return Close(); }
  bool key(string_t& name) override {
    // Members of the top-level object: the stack holds that object alone.
    at_key_ = open_.size() == 1 && name == key_;
    member_ = &(*open_.back())[name];
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const json::exception& error) override {
    error_ = error.what();
    return false;
  }

 private:
  /// Places a value where the document is: the root, the next array element or the member
  /// whose key came last.
  template <typename Value>
  json* Place(Value&& value) {
    if (open_.empty()) {
      result_.value = json(std::forward<Value>(value));
      return &result_.value;
    }
    json* parent = open_.back();
    if (parent->is_array()) {
      parent->emplace_back(std::forward<Value>(value));
      return &parent->back();
    }
    *member_ = json(std::forward<Value>(value));
    return member_;
  }

  template <typename Value>
  bool Scalar(Value&& value, std::string text) {
    if (at_key_) result_.time_text = std::move(text);
    at_key_ = false;
    Place(std::forward<Value>(value));
    return true;
  }

  bool Open(json::value_t type) {
    if (at_key_) result_.time_text = std::string();
    at_key_ = false;
    open_.push_back(Place(type));
    return true;
  }

  bool Close() {
    open_.pop_back();
    return true;
  }

  std::string_view key_;
  JsonWithTime result_;
  /// The objects and arrays being filled, outermost first. Elements of a std::map and the last
  /// element of a vector that only grows at its end keep their address while deeper values fill.
  std::vector<json*> open_;
  json* member_ = nullptr;
  bool at_key_ = false;
  std::string error_;
};

Error ParseError(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message)};
}

}  // namespace

std::string DumpWithTime(const json& object, std::string_view key, Timestamp stamp, int indent) {
  assert(object.is_object() && !object.contains(key));
  const std::string rest = object.dump(indent, ' ', false, json::error_handler_t::replace);
  std::string member = "\"";
  member += key;
  member += indent < 0 ? "\":" : "\": ";
  io::AppendDecimalSeconds(member, stamp);
  if (indent < 0) {
    // "{...}" -> "{"key":t,...}"
    if (object.empty()) return "{" + member + "}";
    return "{" + member + "," + rest.substr(1);
  }
  // "{\n<pad>...\n}" -> "{\n<pad>"key": t,\n<pad>...\n}"
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (object.empty()) return "{\n" + pad + member + "\n}";
  return "{\n" + pad + member + ",\n" + rest.substr(2);
}

Result<JsonWithTime> ParseJsonWithTime(std::string_view text, std::string_view key) {
  DocumentWithNumberText document(key);
  if (!json::sax_parse(text.begin(), text.end(), &document)) {
    return ParseError(document.error().empty() ? "not JSON" : document.error());
  }
  return std::move(document.result());
}

Result<Timestamp> TimeOf(const JsonWithTime& parsed, std::string_view key) {
  const std::string name(key);
  if (!parsed.time_text) return ParseError("no " + name);
  if (parsed.time_text->empty()) return ParseError(name + " is not a number");
  Result<Timestamp> stamp = io::ParseDecimalSeconds(*parsed.time_text);
  if (!stamp.ok()) return ParseError(name + ": " + stamp.error().message);
  return stamp;
}

bool IsJsonText(std::string_view text) {
  return json::accept(text.begin(), text.end());
}

}  // namespace radcal::state::internal
