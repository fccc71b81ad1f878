// The commands that talk to a running radcald through its control socket: `radcal status`,
// `recalibrate`, `approve`, `reject`, `rollback N`, `pause`, `resume`. Each sends one request and
// prints the reply; the exit code is 0 when the daemon did it, 1 when it refused or could not be
// reached, 2 for a wrong command line.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "command_line.hpp"
#include "commands.hpp"
#include "control_client.hpp"
#include "status_text.hpp"

namespace radcal::cli {
namespace {

std::vector<OptionSpec> CommonOptions() {
  return {
      {"--radar", "NAME", "only this radar (default: every radar, or the only one)"},
      {"--socket", "PATH",
       std::string("radcald's control socket (default ") + control::kDefaultSocketPath + ")"},
  };
}

// Sends `request` (with --radar when given) to --socket; prints a refusal to stderr.
std::optional<nlohmann::json> Send(const CommandLine& command_line, const std::string& name,
                                   nlohmann::json request) {
  if (std::optional<std::string> radar = command_line.Value("--radar")) request["radar"] = *radar;
  const std::string socket = command_line.Value("--socket").value_or(control::kDefaultSocketPath);
  Result<nlohmann::json> reply = control::Request(socket, request);
  if (!reply.ok()) {
    std::fprintf(stderr, "radcal %s: %s\n", name.c_str(), reply.error().message.c_str());
    return std::nullopt;
  }
  if (!reply->contains("ok") || (*reply)["ok"] != true) {
    const nlohmann::json& error = (*reply)["error"];
    std::fprintf(stderr, "radcal %s: radcald refused: %s\n", name.c_str(),
                 error.is_string() ? error.get<std::string>().c_str() : "(no reason given)");
    return std::nullopt;
  }
  return std::move(*reply);
}

// One line per radar the command acted on: its state after it and the event it caused.
void PrintCommandReply(const nlohmann::json& reply) {
  if (!reply.contains("radars") || !reply["radars"].is_array()) return;
  for (const nlohmann::json& radar : reply["radars"]) {
    std::string line = radar.value("name", "?") + ": " + radar.value("state", "?");
    if (radar.value("paused", false)) line += ", paused";
    if (radar.contains("event")) line += "; " + radar.value("event", "");
    std::printf("%s\n", line.c_str());
  }
}

int RunSimpleCommand(const Arguments& args, const std::string& name, const std::string& summary) {
  CommandLine command_line(name, summary, CommonOptions());
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;
  const std::optional<nlohmann::json> reply =
      Send(command_line, name, nlohmann::json{{"command", name}});
  if (!reply) return kExitFailure;
  PrintCommandReply(*reply);
  return kExitOk;
}

}  // namespace

int RunStatus(const Arguments& args) {
  std::vector<OptionSpec> options = CommonOptions();
  options.push_back({"--json", "", "print the daemon's reply as JSON, for scripts"});
  CommandLine command_line(
      "status",
      "Prints the state of a running radcald: per radar its state, the active calibration with\n"
      "its 3-sigma bounds, what motion is still needed, its counters and the age of the last\n"
      "samples.",
      options);
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;
  const std::optional<nlohmann::json> reply =
      Send(command_line, "status", nlohmann::json{{"command", "status"}});
  if (!reply) return kExitFailure;
  if (command_line.Has("--json")) {
    std::printf("%s\n", reply->dump(2).c_str());
  } else {
    std::fputs(control::FormatStatus(*reply).c_str(), stdout);
  }
  return kExitOk;
}

int RunRecalibrate(const Arguments& args) {
  return RunSimpleCommand(
      args, "recalibrate",
      "Asks radcald to solve the current window at its next tick, whatever the excitation\n"
      "monitor and the cooldown say (the result is gated as any other).");
}

int RunApprove(const Arguments& args) {
  return RunSimpleCommand(
      args, "approve",
      "Adopts the calibration that waits for approval after a confirmed drift (drift policy\n"
      "hold).");
}

int RunReject(const Arguments& args) {
  return RunSimpleCommand(
      args, "reject", "Discards the calibration that waits for approval and keeps the active one.");
}

int RunPause(const Arguments& args) {
  return RunSimpleCommand(args, "pause",
                          "Stops automatic recalibration (measurements are still taken).");
}

int RunResume(const Arguments& args) {
  return RunSimpleCommand(args, "resume", "Resumes automatic recalibration after a pause.");
}

int RunRollback(const Arguments& args) {
  CommandLine command_line(
      "rollback",
      "Returns to the N-th previous active calibration: `radcal rollback N` (1: the one before\n"
      "the current, 0: the factory calibration of the configuration).",
      CommonOptions());
  // The one positional argument, N, goes before the options.
  if (args.empty() || args[0].starts_with("-")) {
    if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
      std::printf("%s", command_line.Usage().c_str());
      return kExitOk;
    }
    std::fprintf(stderr, "radcal rollback: expected N, the number of calibrations to go back\n%s",
                 command_line.Usage().c_str());
    return kExitUsage;
  }
  const std::string n_text(args[0]);
  std::size_t parsed = 0;
  unsigned long long n = 0;
  try {
    n = std::stoull(n_text, &parsed);
  } catch (const std::exception&) {
    parsed = 0;
  }
  if (parsed != n_text.size() || n_text.empty() || n_text[0] == '-' || n_text[0] == '+') {
    std::fprintf(stderr, "radcal rollback: N must be a whole number >= 0, got '%s'\n",
                 n_text.c_str());
    return kExitUsage;
  }
  if (const auto exit_code = command_line.ParseOrExit(Arguments(args.begin() + 1, args.end()))) {
    return *exit_code;
  }
  const std::optional<nlohmann::json> reply =
      Send(command_line, "rollback", nlohmann::json{{"command", "rollback"}, {"n", n}});
  if (!reply) return kExitFailure;
  PrintCommandReply(*reply);
  return kExitOk;
}

}  // namespace radcal::cli
