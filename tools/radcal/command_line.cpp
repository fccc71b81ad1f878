#include "command_line.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace radcal::cli {
namespace {

Error UsageError(std::string message) {
  return Error{ErrorCode::kInvalidArgument, std::move(message)};
}

}  // namespace

CommandLine::CommandLine(std::string command, std::string summary, std::vector<OptionSpec> specs,
                         std::string program)
    : command_(std::move(command)),
      program_(std::move(program)),
      summary_(std::move(summary)),
      specs_(std::move(specs)) {
  specs_.push_back({"--help", "", "print this help and exit"});
}

const OptionSpec* CommandLine::Find(std::string_view name) const {
  for (const OptionSpec& spec : specs_) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

Status CommandLine::Parse(const std::vector<std::string_view>& args) {
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string_view arg = args[i];
    std::optional<std::string_view> inline_value;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    }
    const OptionSpec* spec = Find(arg);
    if (spec == nullptr) {
      problems.push_back("unknown option '" + std::string(arg) + "'");
      continue;
    }
    if (values_.contains(arg)) {
      problems.push_back("option " + std::string(arg) + " given twice");
      continue;
    }
    if (spec->value_name.empty()) {
      if (inline_value) problems.push_back("option " + spec->name + " takes no value");
      values_.emplace(spec->name, "");
      continue;
    }
    if (inline_value) {
      values_.emplace(spec->name, std::string(*inline_value));
    } else if (i + 1 < args.size()) {
      values_.emplace(spec->name, std::string(args[++i]));
    } else {
      problems.push_back("option " + spec->name + " needs a value " + spec->value_name);
    }
  }
  if (problems.empty()) return Status::Ok();
  std::string message = command_ + ": ";
  for (std::size_t i = 0; i < problems.size(); ++i) message += (i ? "; " : "") + problems[i];
  return UsageError(message);
}

std::optional<int> CommandLine::ParseOrExit(const std::vector<std::string_view>& args) {
  if (Status parsed = Parse(args); !parsed.ok()) {
    std::fprintf(stderr, "radcal %s\n\n%s", parsed.error().message.c_str(), Usage().c_str());
    return 2;
  }
  if (Has("--help")) {
    std::printf("%s", Usage().c_str());
    return 0;
  }
  return std::nullopt;
}

int UsageFailure(const Error& error) {
  std::fprintf(stderr, "radcal %s\n", error.message.c_str());
  return 2;
}

bool CommandLine::Has(std::string_view name) const {
  return values_.contains(name);
}

std::optional<std::string> CommandLine::Value(std::string_view name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

Result<std::string> CommandLine::String(std::string_view name,
                                        std::optional<std::string> fallback) const {
  if (auto value = Value(name)) return *value;
  if (fallback) return *fallback;
  return UsageError(command_ + ": option " + std::string(name) + " is required");
}

Result<double> CommandLine::Double(std::string_view name, std::optional<double> fallback,
                                   double min, double max) const {
  const auto text = Value(name);
  if (!text) {
    if (fallback) return *fallback;
    return UsageError(command_ + ": option " + std::string(name) + " is required");
  }
  double value = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    return UsageError(command_ + ": option " + std::string(name) + " expects a number, got '" +
                      *text + "'");
  }
  if (value < min || value > max) {
    std::ostringstream range;
    range << command_ << ": option " << name << " must be in [" << min << ", " << max << "], got "
          << *text;
    return UsageError(range.str());
  }
  return value;
}

Result<std::uint64_t> CommandLine::Unsigned(std::string_view name,
                                            std::optional<std::uint64_t> fallback) const {
  const auto text = Value(name);
  if (!text) {
    if (fallback) return *fallback;
    return UsageError(command_ + ": option " + std::string(name) + " is required");
  }
  std::uint64_t value = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, value);
  if (ec != std::errc() || ptr != end) {
    return UsageError(command_ + ": option " + std::string(name) +
                      " expects a non-negative integer, got '" + *text + "'");
  }
  return value;
}

std::string CommandLine::Usage() const {
  std::ostringstream out;
  out << "usage: " << (program_.empty() ? command_ : program_ + " " + command_) << " [options]\n"
      << summary_ << "\n\noptions:\n";
  for (const OptionSpec& spec : specs_) {
    std::string left = "  " + spec.name + (spec.value_name.empty() ? "" : " " + spec.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    out << left << " " << spec.help << "\n";
  }
  return out.str();
}

}  // namespace radcal::cli
