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
  /// `program` begins the usage line before `command` ("radcal calibrate"); a program of its own
  /// (radcald) passes its name as `command` and an empty `program`.
  CommandLine(std::string command, std::string summary, std::vector<OptionSpec> specs,
              std::string program = "radcal");

  /// Parses argv after the command name. Every problem is reported, not only the first.
  Status Parse(const std::vector<std::string_view>& args);

  /// Parse for a command's entry point: on a usage error prints it with the usage text and
  /// returns exit code 2; on --help prints the usage and returns 0; otherwise returns nothing and
  /// the command goes on.
  std::optional<int> ParseOrExit(const std::vector<std::string_view>& args);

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
  std::string program_;
  std::string summary_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string, std::less<>> values_;
};

/// The first error among option results, for commands that read several options before acting.
template <typename... Results>
const Error* FirstError(const Results&... results) {
  const Error* first = nullptr;
  ((first = first != nullptr ? first : (results.ok() ? nullptr : &results.error())), ...);
  return first;
}

/// Prints "radcal <message>" to stderr and returns exit code 2.
int UsageFailure(const Error& error);

}  // namespace radcal::cli
