#include "radcal/lcm_pose/pose_subscriber.hpp"

#include <poll.h>
#include <spdlog/spdlog.h>

#include <cassert>
#include <cerrno>
#include <numeric>
#include <system_error>
#include <utility>
#include <variant>

#include "radcal/platform/clock.hpp"

namespace radcal::lcm_pose {

const char* ToString(NextResult result) {
  switch (result) {
    case NextResult::kPose:
      return "pose";
    case NextResult::kTimeout:
      return "timeout";
    case NextResult::kEnded:
      return "ended";
    case NextResult::kStopped:
      return "stopped";
  }
  return "unknown";
}

std::uint64_t PoseSubscriberStats::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

bool PoseSubscriberOptions::IsValid(std::string* error) const {
  std::string reasons;
  const auto fail = [&reasons](const std::string& why) {
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  };
  if (channel.empty()) fail("channel must not be empty");
  std::string validation_error;
  if (!validation.IsValid(&validation_error)) fail(validation_error);
  if (!on_pose && queue_capacity == 0) fail("queue_capacity must be >= 1");
  if (log_first_n_rejections == 0) fail("log_first_n_rejections must be >= 1");
  if (log_every_nth_rejection == 0) fail("log_every_nth_rejection must be >= 1");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

Result<std::unique_ptr<PoseSubscriber>> PoseSubscriber::Start(std::shared_ptr<LcmBus> bus,
                                                              PoseSubscriberOptions options) {
  assert(bus);
  std::string why;
  if (!options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "LCM pose subscriber options: " + why};
  }
  Result<platform::StopSignal> stop = platform::StopSignal::Create();
  if (!stop.ok()) return stop.error();
  if (!bus->ClaimHandler()) {
    return Error{ErrorCode::kFailedPrecondition,
                 "LCM bus '" + bus->url() + "' already has a subscriber dispatching it"};
  }
  std::unique_ptr<PoseSubscriber> subscriber(
      new PoseSubscriber(std::move(bus), std::move(options), std::move(stop).value()));
  if (subscriber->subscription_ == nullptr) {
    return Error{ErrorCode::kIoError,
                 "LCM refused the subscription to '" + subscriber->options_.channel + "'"};
  }
  return subscriber;
}

PoseSubscriber::PoseSubscriber(std::shared_ptr<LcmBus> bus, PoseSubscriberOptions options,
                               platform::StopSignal stop)
    : bus_(std::move(bus)),
      options_(std::move(options)),
      stop_(std::move(stop)),
      validator_(options_.validation) {
  subscription_ =
      lcm_subscribe(bus_->get(), options_.channel.c_str(), &PoseSubscriber::OnLcmMessage, this);
  // Without a subscription the thread would have nothing to do; Start() reports the failure.
  if (subscription_ != nullptr) thread_ = std::thread([this] { Run(); });
}

PoseSubscriber::~PoseSubscriber() {
  RequestStop();
  if (thread_.joinable()) thread_.join();
  // The thread was the only dispatcher, so no callback into this object can be running now.
  if (subscription_ != nullptr) lcm_unsubscribe(bus_->get(), subscription_);
  bus_->ReleaseHandler();
}

void PoseSubscriber::RequestStop() {
  stop_.Raise();
  {
    std::lock_guard lock(mutex_);
    stop_requested_ = true;
  }
  not_empty_.notify_all();
}

void PoseSubscriber::Run() {
  const int lcm_fd = lcm_get_fileno(bus_->get());
  for (;;) {
    pollfd fds[2] = {{stop_.fd(), POLLIN, 0}, {lcm_fd, POLLIN, 0}};
    const int ready = ::poll(fds, 2, -1);
    if (ready < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      spdlog::error("lcm pose: poll failed: {}; no more poses from '{}'",
                    std::generic_category().message(err), options_.channel);
      break;
    }
    if ((fds[0].revents & POLLIN) != 0) return;
    if ((fds[1].revents & POLLIN) == 0) {
      if ((fds[1].revents & (POLLERR | POLLHUP | POLLNVAL)) == 0) continue;
      spdlog::error(
          "lcm pose: LCM's descriptor for '{}' failed (poll events {:#x}); no more "
          "poses from '{}'",
          bus_->url(), fds[1].revents, options_.channel);
      break;
    }
    // Readable: dispatch what is waiting without blocking, then look at the stop signal again.
    if (lcm_handle_timeout(bus_->get(), 0) < 0) {
      // lcm_handle fails at the end of a file:// log as well as on a transport error.
      spdlog::warn(
          "lcm pose: LCM dispatch on '{}' ended (end of a log, or a transport error); no "
          "more poses from '{}'",
          bus_->url(), options_.channel);
      break;
    }
  }
  {
    std::lock_guard lock(mutex_);
    stats_.ended = true;
  }
  not_empty_.notify_all();
}

void PoseSubscriber::OnLcmMessage(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* self) {
  static_cast<PoseSubscriber*>(self)->HandleMessage(rbuf->data, rbuf->data_size);
}

void PoseSubscriber::HandleMessage(const void* data, std::size_t size) {
  const Timestamp received = platform::MonotonicNow();
  // Reject() and Deliver() count the message as received together with its outcome, so stats()
  // never sees one without the other.
  Result<PoseMessage> message = DecodePoseMessage(data, size);
  if (!message.ok()) {
    Reject(message.error().code == ErrorCode::kUnsupported ? RejectReason::kWrongType
                                                           : RejectReason::kMalformed,
           message.error().message);
    return;
  }
  std::variant<StampedPose, PoseRejection> checked = validator_.Check(*message);
  if (auto* rejection = std::get_if<PoseRejection>(&checked)) {
    Reject(rejection->reason, rejection->detail);
    return;
  }
  Deliver(ReceivedPose{std::get<StampedPose>(std::move(checked)), message->metric, received});
}

void PoseSubscriber::Reject(RejectReason reason, const std::string& detail) {
  std::uint64_t count = 0;
  {
    std::lock_guard lock(mutex_);
    ++stats_.received;
    count = ++stats_.rejected[static_cast<std::size_t>(reason)];
  }
  if (count <= options_.log_first_n_rejections || count % options_.log_every_nth_rejection == 0) {
    spdlog::warn("lcm pose: '{}': rejected ({}, #{} of this kind): {}", options_.channel,
                 ToString(reason), count, detail);
  }
}

void PoseSubscriber::Deliver(ReceivedPose&& pose) {
  if (options_.on_pose) {
    {
      std::lock_guard lock(mutex_);
      ++stats_.received;
      ++stats_.accepted;
      ++stats_.delivered;
    }
    options_.on_pose(pose);
    return;
  }
  bool dropped = false;
  std::uint64_t dropped_total = 0;
  {
    std::lock_guard lock(mutex_);
    ++stats_.received;
    ++stats_.accepted;
    if (queue_.size() == options_.queue_capacity) {
      queue_.pop_front();
      dropped = true;
      dropped_total = ++stats_.dropped;
    }
    queue_.push_back(std::move(pose));
  }
  not_empty_.notify_one();
  if (dropped && (dropped_total <= options_.log_first_n_rejections ||
                  dropped_total % options_.log_every_nth_rejection == 0)) {
    spdlog::warn("lcm pose: '{}': queue full ({} poses), dropped the oldest (#{} dropped)",
                 options_.channel, options_.queue_capacity, dropped_total);
  }
}

NextResult PoseSubscriber::Next(Duration timeout, ReceivedPose* pose) {
  assert(!options_.on_pose);
  assert(timeout >= Duration(0));
  assert(pose != nullptr);
  std::unique_lock lock(mutex_);
  not_empty_.wait_for(lock, timeout,
                      [this] { return stop_requested_ || !queue_.empty() || stats_.ended; });
  if (stop_requested_) return NextResult::kStopped;
  if (!queue_.empty()) {
    *pose = std::move(queue_.front());
    queue_.pop_front();
    ++stats_.delivered;
    return NextResult::kPose;
  }
  return stats_.ended ? NextResult::kEnded : NextResult::kTimeout;
}

PoseSubscriberStats PoseSubscriber::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace radcal::lcm_pose
