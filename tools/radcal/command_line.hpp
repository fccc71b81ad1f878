// CommandLine: the option parser shared by every `radcal <command>`.
//
// Each command declares its options once (name, whether it takes a value, help text); the parser
// rejects unknown options, missing values and repeated options with a message naming the option,
// and the same declarations generate the command's --help text, so help and behaviour cannot drift.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::cli {

struct OptionSpec {
  std::string name;        // e.g. "--seed"
  std::string value_name;  // e.g. "N"; empty for a flag that takes no value
  std::string help;
};

class CommandLine {
 public:
  CommandLine(std::string command, std::string summary, std::vector<OptionSpec> specs);

  /// Parses argv after the command name. Every problem is reported, not only the first.
  Status Parse(const std::vector<std::string_view>& args);

  bool Has(std::string_view name) const;
  std::optional<std::string> Value(std::string_view name) const;

  /// Typed accessors: the option's value, or `fallback` when it is absent; an error when present
  /// but malformed or outside [min, max].
  Result<std::string> String(std::string_view name, std::optional<std::string> fallback) const;
  Result<double> Double(std::string_view name, std::optional<double> fallback, double min,
                        double max) const;
  Result<std::uint64_t> Unsigned(std::string_view name,
                                 std::optional<std::uint64_t> fallback) const;

  std::string Usage() const;

 private:
  const OptionSpec* Find(std::string_view name) const;

  std::string command_;
  std::string summary_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string, std::less<>> values_;
};

}  // namespace radcal::cli
