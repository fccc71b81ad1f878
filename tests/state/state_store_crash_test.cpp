// The state store under kill -9: a writer process rewrites active.json and appends to the history
// in a loop, with content that grows and shrinks (files of one to several pages), and is killed
// at pseudo-random moments. After every kill the store must load a whole state: active.json is
// one of the objects the writer wrote (never older than the one loaded before the kill), and the
// history has only whole entries, in order, with at most a torn last line, which the next
// writer's first append removes.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "radcal/state/state_store.hpp"
#include "state_test_support.hpp"

namespace radcal::state {
namespace {

using nlohmann::json;
using testing::ReadWholeFile;
using testing::TempFolder;

constexpr char kRadar[] = "front";
constexpr int kKills = 50;
/// What one writer process does at most before it is killed, so that the files grow by a bounded
/// amount per kill.
constexpr int kIterationsPerWriter = 16;

json Payload(int iteration, int count) {
  json numbers = json::array();
  for (int j = 0; j < count; ++j) numbers.push_back(iteration * 10'000 + j);
  return {{"format", "radcal.calibration"}, {"iteration", iteration}, {"payload", numbers}};
}

DaemonState StateFor(int iteration) {
  return iteration % 5 == 4 ? DaemonState::kSuspect : DaemonState::kCalibrated;
}

Timestamp TimeFor(int iteration) {
  return Timestamp(1'700'000'000'000'000'000 + std::int64_t{iteration} * 50'000'001);
}

/// 64 to 2048 numbers: about 1 to 20 pages of active.json.
ActiveCalibration ActiveFor(int iteration) {
  ActiveCalibration active;
  active.state = StateFor(iteration);
  active.time = TimeFor(iteration);
  active.calibration = Payload(iteration, 64 * (1 + iteration % 32));
  active.resume = {{"iteration", iteration}};
  return active;
}

/// Every sixteenth line spans a few pages, the others are short.
HistoryEntry EntryFor(int iteration) {
  HistoryEntry entry;
  entry.time = TimeFor(iteration);
  entry.event = HistoryEvent::kCalibrationAccepted;
  entry.state = StateFor(iteration);
  entry.radar = kRadar;
  entry.reason = "iteration " + std::to_string(iteration);
  entry.calibration = Payload(iteration, iteration % 16 == 15 ? 1500 : 4);
  return entry;
}

int IterationOf(const json& calibration) {
  return calibration.at("iteration").get<int>();
}

/// The child: resumes after what is stored, builds the content of its next iterations, says it is
/// ready on `report_fd` (-1), then runs them back to back (each: rewrite active.json, append to
/// the history), reporting each one's duration in ns, and waits to be killed. Never returns.
[[noreturn]] void RunWriter(const std::filesystem::path& directory, int report_fd) {
  Result<StateStore> store = StateStore::Open(directory);
  if (!store.ok()) ::_exit(2);
  Result<RadarState> stored = store->LoadRadar(kRadar);
  if (!stored.ok()) ::_exit(3);
  int next = 0;
  if (stored->active) next = IterationOf(stored->active->calibration) + 1;
  if (!stored->history.entries.empty()) {
    next = std::max(next, IterationOf(stored->history.entries.back().calibration) + 1);
  }
  // Built beforehand, so that the kill falls into the store's work, not the test's.
  std::vector<ActiveCalibration> actives;
  std::vector<HistoryEntry> entries;
  for (int i = 0; i < kIterationsPerWriter; ++i) {
    actives.push_back(ActiveFor(next + i));
    entries.push_back(EntryFor(next + i));
  }
  const auto report = [report_fd](std::int64_t value) {
    if (::write(report_fd, &value, sizeof value) != sizeof value) ::_exit(6);
  };
  report(-1);
  for (int i = 0; i < kIterationsPerWriter; ++i) {
    const auto start = std::chrono::steady_clock::now();
    if (!store->WriteActive(kRadar, actives[i]).ok()) ::_exit(4);
    if (!store->AppendHistory(entries[i]).ok()) ::_exit(5);
    report(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() -
                                                                start)
               .count());
  }
  while (true) ::pause();
}

/// The writer's next report; false when it is gone or silent for 30 s.
bool ReadReport(int fd, std::int64_t* value) {
  pollfd readable{fd, POLLIN, 0};
  if (::poll(&readable, 1, 30'000) != 1) return false;
  // Pipe writes of at most PIPE_BUF bytes arrive whole.
  return ::read(fd, value, sizeof *value) == sizeof *value;
}

std::set<std::string> NamesIn(const std::filesystem::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

/// Puts the test's TempFolder on tmpfs (/dev/shm) when there is one, for the test's lifetime. A
/// SIGKILL leaves the page cache intact, so what the kills leave behind is the same on any file
/// system; on tmpfs the test's several hundred fsyncs cost nothing instead of seconds on a disk.
class TemporaryFolderOnTmpfs {
 public:
  TemporaryFolderOnTmpfs() {
    if (const char* previous = std::getenv("TMPDIR")) previous_ = previous;
    if (::access("/dev/shm", W_OK | X_OK) == 0) ::setenv("TMPDIR", "/dev/shm", 1);
  }
  TemporaryFolderOnTmpfs(const TemporaryFolderOnTmpfs&) = delete;
  TemporaryFolderOnTmpfs& operator=(const TemporaryFolderOnTmpfs&) = delete;
  ~TemporaryFolderOnTmpfs() {
    if (previous_) {
      ::setenv("TMPDIR", previous_->c_str(), 1);
    } else {
      ::unsetenv("TMPDIR");
    }
  }

 private:
  std::optional<std::string> previous_;
};

TEST(StateStoreCrash, KillNineAtRandomMomentsNeverLeavesAHalfWrittenState) {
  const TemporaryFolderOnTmpfs on_tmpfs;
  TempFolder folder;
  const std::filesystem::path directory = folder.path() / "state";
  std::mt19937 random(20'240'611);
  int loaded_iteration = -1;
  int torn_tails = 0;
  int stale_temporaries = 0;
  int between_writes = 0;
  std::int64_t time_ns = 0;
  int iterations_timed = 0;

  for (int kill = 0; kill < kKills; ++kill) {
    int reports[2];
    ASSERT_EQ(::pipe(reports), 0);
    const pid_t writer = ::fork();
    ASSERT_GE(writer, 0);
    if (writer == 0) {
      ::close(reports[0]);
      RunWriter(directory, reports[1]);
    }
    ::close(reports[1]);
    std::int64_t report = 0;
    const bool ready = ReadReport(reports[0], &report) && report == -1;
    // The kill: after a random number of finished iterations, then a random part of one. The
    // parent sleeps rather than spins, so that it leaves the CPU to the writer on a busy machine;
    // the sleep only places the kill, nothing waits on it.
    const int finished = std::uniform_int_distribution<int>(0, kIterationsPerWriter / 2)(random);
    bool reported = ready;
    for (int i = 0; i < finished && reported; ++i) {
      reported = ReadReport(reports[0], &report);
      if (reported) {
        time_ns += report;
        ++iterations_timed;
      }
    }
    if (reported && iterations_timed > 0) {
      std::uniform_int_distribution<std::int64_t> delay_ns(0, time_ns / iterations_timed);
      std::this_thread::sleep_for(std::chrono::nanoseconds(delay_ns(random)));
    }
    ::kill(writer, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(writer, &status, 0), writer);
    ::close(reports[0]);
    ASSERT_TRUE(reported) << "kill " << kill << ": the writer stopped reporting";
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "kill " << kill << ": the writer failed with exit code " << WEXITSTATUS(status);

    const std::filesystem::path radar_folder = directory / kRadar;
    for (const std::string& name : NamesIn(radar_folder)) {
      if (name != "active.json" && name != "history.jsonl") ++stale_temporaries;
    }
    Result<StateStore> store = StateStore::Open(directory);
    ASSERT_TRUE(store.ok()) << store.error().ToString();
    EXPECT_EQ(NamesIn(radar_folder), (std::set<std::string>{"active.json", "history.jsonl"}))
        << "kill " << kill << ": Open left a temporary file";
    Result<RadarState> stored = store->LoadRadar(kRadar);
    ASSERT_TRUE(stored.ok()) << "kill " << kill << ": " << stored.error().ToString();

    // active.json: whole, one the writer wrote, never older than before.
    ASSERT_TRUE(stored->active.has_value()) << "kill " << kill;
    const int active_iteration = IterationOf(stored->active->calibration);
    EXPECT_EQ(*stored->active, ActiveFor(active_iteration)) << "kill " << kill;
    EXPECT_GE(active_iteration, loaded_iteration) << "kill " << kill;
    loaded_iteration = active_iteration;

    // history.jsonl: whole entries in order, at most a torn last line.
    const HistoryContents& history = stored->history;
    ASSERT_FALSE(history.entries.empty());
    for (std::size_t i = 0; i < history.entries.size(); ++i) {
      const int iteration = IterationOf(history.entries[i].calibration);
      ASSERT_EQ(history.entries[i], EntryFor(iteration)) << "kill " << kill << ", entry " << i;
      if (i > 0) {
        ASSERT_GT(iteration, IterationOf(history.entries[i - 1].calibration)) << "kill " << kill;
      }
    }
    ASSERT_LE(history.problems.size(), 1u) << history.problems.front().message;
    if (!history.problems.empty()) {
      EXPECT_TRUE(history.problems[0].torn_tail) << history.problems[0].message;
      EXPECT_EQ(history.problems[0].line, history.entries.size() + 1);
      ++torn_tails;
    }
    // The history entry follows the active.json write of the same iteration.
    const int last_entry = IterationOf(history.entries.back().calibration);
    if (last_entry == active_iteration - 1) ++between_writes;
    EXPECT_TRUE(last_entry == active_iteration || last_entry == active_iteration - 1)
        << "kill " << kill << ": active " << active_iteration << ", last entry " << last_entry;
  }

  // The next append repairs a torn tail: the file is valid JSONL, every line whole.
  Result<StateStore> store = StateStore::Open(directory);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store->AppendHistory(EntryFor(loaded_iteration + 1)).ok());
  const std::string text = ReadWholeFile(store->HistoryPath(kRadar));
  ASSERT_EQ(text.back(), '\n');
  const HistoryContents final_history = ParseHistory(text, "history.jsonl", kRadar);
  EXPECT_TRUE(final_history.problems.empty()) << final_history.problems.front().message;
  EXPECT_EQ(final_history.entries.back(), EntryFor(loaded_iteration + 1));
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')),
            final_history.entries.size());
  RecordProperty("active_iterations", loaded_iteration + 1);
  RecordProperty("torn_history_tails", torn_tails);
  RecordProperty("stale_temporaries_removed", stale_temporaries);
  RecordProperty("kills_between_active_and_history", between_writes);
}

}  // namespace
}  // namespace radcal::state
