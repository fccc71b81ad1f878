// CalibrationSupervisor: the state and event sequences of first calibration, knock (adopt, hold
// then approve or reject), rollback and restore; status per group and counters.
#include "radcal/online/calibration_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "calibration_report_builder.hpp"

namespace radcal::online {
namespace {

using testing::DiagonalCovariance;
using testing::kDeg;
using testing::MakeReport;
using testing::Mounting;
using testing::Moved;
using testing::NominalMounting;
using testing::WindowBegin;
using testing::WindowCovariance;
using testing::WindowEnd;
using testing::WindowSampler;
using Kind = SupervisorEventKind;
using State = SupervisorState;

Timestamp Now(int i) {
  return WindowEnd(i) + Duration(5'000'000'000);
}

// (kind, state after) of every event, for comparing sequences.
std::vector<std::pair<Kind, State>> Sequence(const std::vector<SupervisorEvent>& events) {
  std::vector<std::pair<Kind, State>> sequence;
  for (const SupervisorEvent& event : events) sequence.emplace_back(event.kind, event.state);
  return sequence;
}

std::string Text(const std::vector<SupervisorEvent>& events) {
  std::string text;
  for (const SupervisorEvent& event : events) text += event.Describe() + "\n";
  return text;
}

Tangent Knock() {
  Tangent knock = Tangent::Zero();
  knock.head<3>() = 2 * kDeg * Eigen::Vector3d(0.0, 1.0, 1.0).normalized();
  knock.segment<3>(3) = Eigen::Vector3d(0.0, 0.05, 0.0);
  return knock;
}

// Distance of an estimate from a mounting in the tangent.
Tangent ErrorOf(const CalibrationEstimate& estimate, const Mounting& truth) {
  CalibrationEstimate reference = estimate;
  reference.T_cr.R = truth.R_cr;
  reference.T_cr.t = truth.t_cr;
  reference.time_offset_s = truth.tau_s;
  return Minus(estimate, reference);
}

// Feeds windows of a mounting with the window noise.
class Feeder {
 public:
  Feeder(CalibrationSupervisor* supervisor, std::uint64_t seed)
      : supervisor_(supervisor), sampler_(WindowCovariance(), seed) {}

  std::vector<SupervisorEvent> Window(const Mounting& truth) {
    return Report(MakeReport(sampler_.Draw(truth), WindowCovariance()));
  }
  std::vector<SupervisorEvent> Report(const calib::CalibrationReport& report) {
    const int i = next_++;
    return supervisor_->OnCalibration(report, WindowBegin(i), WindowEnd(i), Now(i));
  }
  int next() const { return next_; }

 private:
  CalibrationSupervisor* supervisor_;
  WindowSampler sampler_;
  int next_ = 0;
};

calib::CalibrationReport DegenerateReport() {
  calib::CalibrationReport report = MakeReport(NominalMounting(), WindowCovariance());
  report.result.status = calib::CalibrationStatus::kDegenerate;
  report.result.message = "rotation about camera z is weakly excited";
  return report;
}

TEST(CalibrationSupervisorTest, FirstCalibration) {
  CalibrationSupervisor supervisor;
  EXPECT_EQ(supervisor.state(), State::kUncalibrated);
  EXPECT_EQ(supervisor.active(), nullptr);
  Feeder feed(&supervisor, 1);
  const Mounting truth = NominalMounting();

  // A rejected window changes nothing but the counters.
  const std::vector<SupervisorEvent> rejected = feed.Report(DegenerateReport());
  ASSERT_EQ(
      Sequence(rejected),
      (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationRejected, State::kUncalibrated}}));
  EXPECT_EQ(rejected[0].rejection, RejectionReason::kDegenerate);
  EXPECT_NE(rejected[0].reason.find("weakly excited"), std::string::npos);
  EXPECT_EQ(rejected[0].time, Now(0));
  EXPECT_FALSE(rejected[0].estimate.has_value());

  // The first accepted window is adopted at once.
  const std::vector<SupervisorEvent> first = feed.Window(truth);
  ASSERT_EQ(Sequence(first),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kUncalibrated},
                                                 {Kind::kCalibrationAdopted, State::kCalibrated}}))
      << Text(first);
  ASSERT_TRUE(first[1].estimate.has_value());
  ASSERT_NE(supervisor.active(), nullptr);
  EXPECT_EQ(supervisor.active()->window_end, WindowEnd(1));

  // Consistent windows are fused: the active covariance shrinks like 1 / n.
  for (int i = 0; i < 9; ++i) {
    const std::vector<SupervisorEvent> events = feed.Window(truth);
    ASSERT_EQ(
        Sequence(events),
        (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kCalibrated}}))
        << Text(events);
  }
  EXPECT_NEAR(supervisor.active()->covariance(0, 0), WindowCovariance()(0, 0) / 10,
              1e-6 * WindowCovariance()(0, 0));
  EXPECT_EQ(supervisor.windows_seen(), 11u);
  EXPECT_EQ(supervisor.windows_accepted(), 10u);
  EXPECT_EQ(supervisor.rejections()[static_cast<std::size_t>(RejectionReason::kDegenerate)], 1u);
  EXPECT_TRUE(supervisor.history().empty());
  const std::string line = supervisor.Describe();
  EXPECT_NE(line.find("calibrated"), std::string::npos) << line;
  EXPECT_NE(line.find("degenerate 1"), std::string::npos) << line;
}

// Adopt policy: the first post-knock window is suspect and not fused, the second confirms and the
// fused post-knock windows become the active calibration.
TEST(CalibrationSupervisorTest, KnockWithAdopt) {
  CalibrationSupervisor supervisor;
  Feeder feed(&supervisor, 2);
  const Mounting truth = NominalMounting();
  const Mounting knocked = Moved(truth, Knock());
  for (int i = 0; i < 10; ++i) feed.Window(truth);
  const CalibrationEstimate before = *supervisor.active();

  const std::vector<SupervisorEvent> first = feed.Window(knocked);
  ASSERT_EQ(Sequence(first),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kCalibrated},
                                                 {Kind::kDriftSuspected, State::kSuspect}}))
      << Text(first);
  EXPECT_NE(first[1].reason.find("window 1 of 2"), std::string::npos) << first[1].reason;
  // Not fused.
  EXPECT_LE(Minus(*supervisor.active(), before).norm(), 1e-15);
  EXPECT_EQ(supervisor.active()->covariance, before.covariance);
  ASSERT_NE(supervisor.candidate(), nullptr);

  const std::vector<SupervisorEvent> second = feed.Window(knocked);
  ASSERT_EQ(Sequence(second),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kSuspect},
                                                 {Kind::kDriftConfirmed, State::kDrifted},
                                                 {Kind::kCalibrationAdopted, State::kCalibrated}}))
      << Text(second);
  EXPECT_EQ(supervisor.state(), State::kCalibrated);
  EXPECT_EQ(supervisor.candidate(), nullptr);
  // The two post-knock windows, fused: near the knocked mounting, half the window covariance.
  const Tangent e = ErrorOf(*supervisor.active(), knocked);
  EXPECT_LT(e.dot(supervisor.active()->covariance.inverse() * e), 24.3);
  EXPECT_NEAR(supervisor.active()->covariance(1, 1), WindowCovariance()(1, 1) / 2,
              1e-6 * WindowCovariance()(1, 1));
  ASSERT_EQ(supervisor.history().size(), 1u);
  EXPECT_LE(Minus(supervisor.history()[0], before).norm(), 1e-15);

  // The new calibration is the reference: knocked windows are consistent and fused.
  const std::vector<SupervisorEvent> after = feed.Window(knocked);
  ASSERT_EQ(Sequence(after),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kCalibrated}}))
      << Text(after);
}

// Hold policy: the confirmed candidate waits; more agreeing windows fuse into it; Approve adopts.
TEST(CalibrationSupervisorTest, KnockWithHoldThenApprove) {
  CalibrationSupervisorOptions options;
  options.policy = AdoptionPolicy::kHold;
  CalibrationSupervisor supervisor(options);
  Feeder feed(&supervisor, 3);
  const Mounting truth = NominalMounting();
  const Mounting knocked = Moved(truth, Knock());
  for (int i = 0; i < 10; ++i) feed.Window(truth);
  const CalibrationEstimate before = *supervisor.active();
  EXPECT_FALSE(supervisor.Approve(Now(99)).ok());

  feed.Window(knocked);
  const std::vector<SupervisorEvent> second = feed.Window(knocked);
  ASSERT_EQ(Sequence(second),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kSuspect},
                                                 {Kind::kDriftConfirmed, State::kDrifted}}))
      << Text(second);
  ASSERT_TRUE(second[1].estimate.has_value());
  // The active calibration is untouched while the candidate waits.
  EXPECT_LE(Minus(*supervisor.active(), before).norm(), 1e-15);

  const std::vector<SupervisorEvent> third = feed.Window(knocked);
  ASSERT_EQ(Sequence(third),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kDrifted}}))
      << Text(third);
  ASSERT_NE(supervisor.candidate(), nullptr);
  EXPECT_NEAR(supervisor.candidate()->covariance(1, 1), WindowCovariance()(1, 1) / 3,
              1e-6 * WindowCovariance()(1, 1));

  const Result<SupervisorEvent> approved = supervisor.Approve(Now(50));
  ASSERT_TRUE(approved.ok()) << approved.error().message;
  EXPECT_EQ(approved->kind, Kind::kCalibrationAdopted);
  EXPECT_EQ(approved->state, State::kCalibrated);
  EXPECT_EQ(approved->time, Now(50));
  EXPECT_EQ(supervisor.state(), State::kCalibrated);
  const Tangent e = ErrorOf(*supervisor.active(), knocked);
  EXPECT_LT(e.dot(supervisor.active()->covariance.inverse() * e), 24.3);
  EXPECT_EQ(supervisor.history().size(), 1u);
  EXPECT_FALSE(supervisor.Reject(Now(51)).ok());
}

// Hold policy, rejected: the old calibration stays, and knocked windows raise a new suspicion.
TEST(CalibrationSupervisorTest, KnockWithHoldThenReject) {
  CalibrationSupervisorOptions options;
  options.policy = AdoptionPolicy::kHold;
  CalibrationSupervisor supervisor(options);
  Feeder feed(&supervisor, 4);
  const Mounting truth = NominalMounting();
  const Mounting knocked = Moved(truth, Knock());
  for (int i = 0; i < 10; ++i) feed.Window(truth);
  const CalibrationEstimate before = *supervisor.active();
  feed.Window(knocked);
  feed.Window(knocked);
  ASSERT_EQ(supervisor.state(), State::kDrifted);
  const Result<SupervisorEvent> rejected = supervisor.Reject(Now(40));
  ASSERT_TRUE(rejected.ok()) << rejected.error().message;
  EXPECT_EQ(rejected->kind, Kind::kCalibrationRejected);
  EXPECT_EQ(rejected->rejection, RejectionReason::kRejectedByOperator);
  EXPECT_EQ(rejected->state, State::kCalibrated);
  EXPECT_EQ(rejected->time, Now(40));
  ASSERT_TRUE(rejected->estimate.has_value());
  EXPECT_GT(Minus(*rejected->estimate, before).norm(), 1e-3);
  EXPECT_EQ(supervisor.rejections()[static_cast<std::size_t>(RejectionReason::kRejectedByOperator)],
            1u);
  EXPECT_EQ(supervisor.state(), State::kCalibrated);
  EXPECT_EQ(supervisor.candidate(), nullptr);
  EXPECT_LE(Minus(*supervisor.active(), before).norm(), 1e-15);
  EXPECT_TRUE(supervisor.history().empty());
  const std::vector<SupervisorEvent> again = feed.Window(knocked);
  ASSERT_EQ(Sequence(again),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kCalibrated},
                                                 {Kind::kDriftSuspected, State::kSuspect}}))
      << Text(again);
  // A window of the old mounting clears the suspicion and is fused.
  const std::vector<SupervisorEvent> back = feed.Window(truth);
  ASSERT_EQ(Sequence(back),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kCalibrated}}))
      << Text(back);
  EXPECT_NE(back[0].reason.find("suspicion is cleared"), std::string::npos) << back[0].reason;
  EXPECT_LT(supervisor.active()->covariance(0, 0), before.covariance(0, 0));
}

// The factory calibration is the start and always kept; Rollback(n) goes back n calibrations,
// Rollback(0) to the factory one, and is itself undone by Rollback(1).
TEST(CalibrationSupervisorTest, Rollback) {
  const Mounting truth = NominalMounting();
  CalibrationEstimate factory =
      testing::EstimateOf(MakeReport(truth, DiagonalCovariance(1 * kDeg, 0.02, 0.005)), -1);
  CalibrationSupervisor supervisor(CalibrationSupervisorOptions(), factory);
  EXPECT_EQ(supervisor.state(), State::kCalibrated);
  ASSERT_NE(supervisor.active(), nullptr);
  Feeder feed(&supervisor, 5);
  // Windows consistent with the factory calibration are fused into it.
  for (int i = 0; i < 5; ++i) feed.Window(truth);
  EXPECT_LT(supervisor.active()->covariance(0, 0), factory.covariance(0, 0) / 5);
  const CalibrationEstimate first = *supervisor.active();
  const Mounting knocked = Moved(truth, Knock());
  feed.Window(knocked);
  feed.Window(knocked);
  ASSERT_EQ(supervisor.history().size(), 1u);
  const CalibrationEstimate second = *supervisor.active();

  const Result<SupervisorEvent> to_first = supervisor.Rollback(1, Now(40));
  ASSERT_TRUE(to_first.ok());
  EXPECT_EQ(to_first->kind, Kind::kRollback);
  EXPECT_EQ(to_first->state, State::kCalibrated);
  ASSERT_TRUE(to_first->estimate.has_value());
  EXPECT_LE(Minus(*supervisor.active(), first).norm(), 1e-15);
  EXPECT_EQ(supervisor.history().size(), 2u);
  EXPECT_LE(Minus(supervisor.history()[0], second).norm(), 1e-15);

  const Result<SupervisorEvent> to_factory = supervisor.Rollback(0, Now(41));
  ASSERT_TRUE(to_factory.ok());
  EXPECT_NE(to_factory->reason.find("factory"), std::string::npos);
  EXPECT_LE(Minus(*supervisor.active(), factory).norm(), 1e-15);
  EXPECT_EQ(supervisor.active()->covariance, factory.covariance);
  // The factory calibration itself never changes.
  EXPECT_EQ(supervisor.factory()->covariance, factory.covariance);

  EXPECT_EQ(supervisor.Rollback(99, Now(42)).error().code, ErrorCode::kOutOfRange);

  // Without a factory calibration, rolling back to it leaves no calibration.
  CalibrationSupervisor bare;
  Feeder bare_feed(&bare, 6);
  bare_feed.Window(truth);
  const Result<SupervisorEvent> none = bare.Rollback(0, Now(3));
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->state, State::kUncalibrated);
  EXPECT_FALSE(none->estimate.has_value());
  EXPECT_EQ(bare.active(), nullptr);
  ASSERT_EQ(bare.history().size(), 1u);
  // And the next window is adopted at once.
  EXPECT_EQ(Sequence(bare_feed.Window(truth)).back(),
            std::make_pair(Kind::kCalibrationAdopted, State::kCalibrated));
}

// After a restart: the active calibration resumes and keeps fusing; a waiting candidate can still
// be approved; what does not fit together is refused.
TEST(CalibrationSupervisorTest, Restore) {
  const Mounting truth = NominalMounting();
  CalibrationSupervisor running;
  Feeder feed(&running, 7);
  for (int i = 0; i < 10; ++i) feed.Window(truth);
  const CalibrationEstimate persisted = *running.active();

  CalibrationSupervisor restarted;
  ASSERT_TRUE(restarted.Restore(persisted, State::kCalibrated).ok());
  EXPECT_EQ(restarted.state(), State::kCalibrated);
  Feeder feed_after(&restarted, 8);
  const std::vector<SupervisorEvent> events = feed_after.Window(truth);
  ASSERT_EQ(Sequence(events),
            (std::vector<std::pair<Kind, State>>{{Kind::kCalibrationAccepted, State::kCalibrated}}))
      << Text(events);
  // Feeder 8 starts at window 0, inside the persisted span: it adds nothing new.
  EXPECT_EQ(restarted.active()->covariance, persisted.covariance);
  // A knock against the restored calibration is found as against the running one.
  const Mounting knocked = Moved(truth, Knock());
  Feeder late(&restarted, 9);
  for (int i = 0; i < 20; ++i) late.Window(truth);
  EXPECT_EQ(Sequence(late.Window(knocked)).back().first, Kind::kDriftSuspected);

  // Suspect resumes as calibrated.
  CalibrationSupervisor suspect;
  ASSERT_TRUE(suspect.Restore(persisted, State::kSuspect).ok());
  EXPECT_EQ(suspect.state(), State::kCalibrated);

  // Drifted under hold, with its candidate.
  CalibrationSupervisorOptions hold;
  hold.policy = AdoptionPolicy::kHold;
  CalibrationSupervisor drifted(hold);
  const CalibrationEstimate candidate =
      testing::EstimateOf(MakeReport(knocked, WindowCovariance()), 40);
  ASSERT_TRUE(drifted.Restore(persisted, State::kDrifted, candidate).ok());
  EXPECT_EQ(drifted.state(), State::kDrifted);
  const Result<SupervisorEvent> approved = drifted.Approve(Now(41));
  ASSERT_TRUE(approved.ok());
  EXPECT_LE(Minus(*drifted.active(), candidate).norm(), 1e-15);

  // What does not fit.
  CalibrationSupervisor invalid;
  EXPECT_FALSE(invalid.Restore(std::nullopt, State::kCalibrated).ok());
  EXPECT_FALSE(invalid.Restore(persisted, State::kUncalibrated).ok());
  EXPECT_FALSE(invalid.Restore(persisted, State::kDrifted, candidate).ok());  // adopt policy
  EXPECT_FALSE(drifted.Restore(persisted, State::kDrifted).ok());             // no candidate
  EXPECT_FALSE(invalid.Restore(persisted, State::kCalibrated, candidate).ok());
  EXPECT_TRUE(invalid.Restore(std::nullopt, State::kUncalibrated).ok());
  EXPECT_EQ(invalid.active(), nullptr);
}

// Every rejection reason is counted under its own code.
TEST(CalibrationSupervisorTest, CountsEveryRejectionReason) {
  CalibrationSupervisor supervisor;
  Feeder feed(&supervisor, 10);
  const Mounting truth = NominalMounting();
  calib::CalibrationReport failed = MakeReport(truth, WindowCovariance());
  failed.result.status = calib::CalibrationStatus::kFailed;
  feed.Report(failed);
  feed.Report(DegenerateReport());
  feed.Report(DegenerateReport());
  calib::CalibrationReport refused = MakeReport(truth, WindowCovariance());
  refused.static_scene_refused = true;
  feed.Report(refused);
  feed.Report(MakeReport(truth, WindowCovariance(), 3.0));
  feed.Report(MakeReport(truth, DiagonalCovariance(1 * kDeg, 0.005, 0.0005)));
  const std::vector<SupervisorEvent> reversed = supervisor.OnCalibration(
      MakeReport(truth, WindowCovariance()), WindowEnd(20), WindowBegin(20), Now(20));
  ASSERT_EQ(reversed.size(), 1u);
  EXPECT_EQ(reversed[0].rejection, RejectionReason::kInvalidWindow);
  const auto count = [&](RejectionReason reason) {
    return supervisor.rejections()[static_cast<std::size_t>(reason)];
  };
  EXPECT_EQ(count(RejectionReason::kFailed), 1u);
  EXPECT_EQ(count(RejectionReason::kDegenerate), 2u);
  EXPECT_EQ(count(RejectionReason::kStaticSceneRefused), 1u);
  EXPECT_EQ(count(RejectionReason::kResidualTooHigh), 1u);
  EXPECT_EQ(count(RejectionReason::kRotationUncertain), 1u);
  EXPECT_EQ(count(RejectionReason::kInvalidWindow), 1u);
  EXPECT_EQ(count(RejectionReason::kNone), 0u);
  EXPECT_EQ(supervisor.windows_seen(), 7u);
  EXPECT_EQ(supervisor.windows_accepted(), 0u);
  EXPECT_EQ(supervisor.state(), State::kUncalibrated);
}

// Status per group for the display.
TEST(CalibrationSupervisorTest, GroupStatusAndProgress) {
  const Mounting truth = NominalMounting();
  CalibrationSupervisor supervisor;
  CalibrationProgress progress = supervisor.Progress();
  EXPECT_EQ(progress.rotation.status, GroupStatus::kNotAccepted);
  EXPECT_TRUE(std::isinf(progress.rotation.bound_3sigma));
  EXPECT_EQ(progress.rotation.progress, 0.0);
  Feeder feed(&supervisor, 11);
  feed.Report(DegenerateReport());
  EXPECT_EQ(supervisor.Progress().translation.status, GroupStatus::kConverging);

  // One window: 0.1 deg, 5 mm, 0.5 ms against limits 0.5 deg, 20 mm, 2 ms.
  feed.Report(MakeReport(truth, WindowCovariance(), 1.0, 0.9, 1e-4));
  progress = supervisor.Progress();
  EXPECT_EQ(progress.rotation.status, GroupStatus::kAccepted);
  EXPECT_NEAR(progress.rotation.bound_3sigma, 0.3 * kDeg, 1e-9);
  EXPECT_DOUBLE_EQ(progress.rotation.progress, 1.0);
  EXPECT_EQ(progress.translation.status, GroupStatus::kAccepted);
  EXPECT_EQ(progress.time_offset.status, GroupStatus::kAccepted);
  // Scale 0.9 +- 0.01 against 1 % of 0.9: converging at 90 %.
  EXPECT_EQ(progress.scale.status, GroupStatus::kConverging);
  EXPECT_NEAR(progress.scale.bound_3sigma, 0.03, 1e-12);
  EXPECT_NEAR(progress.scale.progress, 0.9, 1e-12);
  EXPECT_NE(progress.Describe().find("rotation accepted"), std::string::npos)
      << progress.Describe();

  // A coarse factory calibration alone: converging once windows are seen, with its progress.
  const CalibrationEstimate factory =
      testing::EstimateOf(MakeReport(truth, DiagonalCovariance(2 * kDeg, 0.05, 0.004)), 0);
  CalibrationSupervisor with_factory(CalibrationSupervisorOptions(), factory);
  EXPECT_EQ(with_factory.Progress().rotation.status, GroupStatus::kNotAccepted);
  Feeder factory_feed(&with_factory, 12);
  factory_feed.Report(DegenerateReport());
  progress = with_factory.Progress();
  EXPECT_EQ(progress.rotation.status, GroupStatus::kConverging);
  EXPECT_NEAR(progress.rotation.progress, 0.25, 1e-9);
  EXPECT_NEAR(progress.translation.progress, 0.4, 1e-9);
  EXPECT_NEAR(progress.time_offset.progress, 0.5, 1e-9);
  // Metric egomotion: the scale is known.
  EXPECT_EQ(progress.scale.bound_3sigma, 0.0);
}

// A window's events carry the window's estimate; Describe prints the whole line.
TEST(CalibrationSupervisorTest, EventsArePrintable) {
  CalibrationSupervisor supervisor;
  Feeder feed(&supervisor, 13);
  const std::vector<SupervisorEvent> events = feed.Window(NominalMounting());
  ASSERT_EQ(events.size(), 2u);
  ASSERT_TRUE(events[0].estimate.has_value());
  EXPECT_EQ(events[0].estimate->window_begin, WindowBegin(0));
  const std::string line = events[1].Describe();
  EXPECT_NE(line.find("65.000 s calibration_adopted -> calibrated: the first accepted window"),
            std::string::npos)
      << line;
  const std::string rejected = feed.Report(DegenerateReport())[0].Describe();
  EXPECT_NE(rejected.find("calibration_rejected (degenerate) -> calibrated"), std::string::npos)
      << rejected;
  std::string error;
  EXPECT_TRUE(supervisor.options().IsValid(&error)) << error;
  EXPECT_NE(supervisor.options().Describe().find("policy adopt"), std::string::npos);
}

}  // namespace
}  // namespace radcal::online
