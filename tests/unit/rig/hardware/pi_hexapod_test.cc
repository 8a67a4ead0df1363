// The PI hexapod driver against the emulated controller over loopback TCP: every command's
// happy path and its error path, and the injected faults (a stalled controller, a dropped
// link, a refused command) as the statuses the rig acts on.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "rig/hardware/emu/gcs_server.h"
#include "rig/hardware/pi_hexapod.h"

namespace conelab::rig {
namespace {

std::unique_ptr<GcsServer> StartEmulator(std::vector<std::string> faults = {}) {
  HexapodEmulatorOptions options;
  options.reference_s = 0.2;
  for (const std::string& f : faults) options.faults.push_back(*ParseEmulatorFault(f));
  StatusOr<std::unique_ptr<GcsServer>> server = GcsServer::Start("127.0.0.1:0", options);
  EXPECT_TRUE(server.ok()) << server.status().ToString();
  return server.ok() ? *std::move(server) : nullptr;
}

std::unique_ptr<PiHexapod> ConnectTo(const GcsServer& server, double timeout_s = 1.0) {
  PiHexapodOptions options;
  options.endpoint = "127.0.0.1:" + std::to_string(server.port());
  options.timeout_s = timeout_s;
  StatusOr<std::unique_ptr<PiHexapod>> h = PiHexapod::Connect(options);
  EXPECT_TRUE(h.ok()) << h.status().ToString();
  return h.ok() ? *std::move(h) : nullptr;
}

bool WaitOnTarget(PiHexapod& h, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < end) {
    StatusOr<bool> on = h.OnTarget();
    if (on.ok() && *on) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(PiHexapod, IdentifiesReferencesMovesAndReadsBack) {
  std::unique_ptr<GcsServer> emu = StartEmulator();
  std::unique_ptr<PiHexapod> h = ConnectTo(*emu);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(*h->Identify(), "conelab,C-887 emulator,0,conelab-emu-hexapod");
  EXPECT_FALSE(*h->Referenced());
  // GIVEN a move before referencing THEN the controller's refusal names MOV and error 5
  const Status early = h->Move({1, 0, 0, 0, 0, 0});
  EXPECT_EQ(early.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(early.message().find("GCS error 5"), std::string::npos) << early.message();
  ASSERT_TRUE(h->SetServo(true).ok());
  EXPECT_TRUE(*h->ServoOn());
  ASSERT_TRUE(h->Reference().ok());
  EXPECT_TRUE(*h->Referenced());
  EXPECT_TRUE(*h->Ready());
  // Velocity: set and read back; out of the controller's range refused as OUT_OF_RANGE.
  ASSERT_TRUE(h->SetVelocity(20).ok());
  EXPECT_EQ(*h->Velocity(), 20.0);
  EXPECT_EQ(h->SetVelocity(1e6).code(), StatusCode::kOutOfRange);
  // Pivot.
  ASSERT_TRUE(h->SetPivot({0, 0, 100}).ok());
  EXPECT_EQ(*h->Pivot(), Eigen::Vector3d(0, 0, 100));
  // Reachability before motion: the workspace of the twin's geometry.
  EXPECT_TRUE(*h->Reachable({2, -1, 3, 1.5, -1, 0.5}));
  EXPECT_FALSE(*h->Reachable({400, 0, 0, 0, 0, 0}));
  EXPECT_EQ(h->Move({400, 0, 0, 0, 0, 0}).code(), StatusCode::kOutOfRange);
  // WHEN it moves to a reachable pose THEN it gets there, as its measured pose says
  const gcs::GcsPose target = {2, -1, 3, 1.5, -1, 0.5};
  ASSERT_TRUE(h->Move(target).ok());
  EXPECT_NE(*h->MovingAxes(), 0u);
  ASSERT_TRUE(WaitOnTarget(*h, 5.0));
  EXPECT_EQ(*h->MovingAxes(), 0u);
  const gcs::GcsPose at = *h->Position();
  for (size_t i = 0; i < 6; ++i) EXPECT_NEAR(at[i], target[i], 1e-3) << gcs::kAxes[i];
  // A pivot change with U, V, W not 0 is the controller's error 9.
  EXPECT_EQ(h->SetPivot({0, 0, 50}).code(), StatusCode::kFailedPrecondition);
  // Stops leave error 10 behind, which they clear.
  ASSERT_TRUE(h->Move({0, 0, 0, 0, 0, 0}).ok());
  EXPECT_TRUE(h->Halt().ok());
  EXPECT_EQ(*h->LastError(), 0);
  EXPECT_TRUE(h->Stop().ok());
  EXPECT_GT(h->last_round_trip_s(), 0.0);
  EXPECT_LT(h->last_round_trip_s(), 0.1);
}

TEST(PiHexapod, PlaysATrajectoryAtTheServoRateAndRecordsTheMeasuredPose) {
  std::unique_ptr<GcsServer> emu = StartEmulator();
  std::unique_ptr<PiHexapod> h = ConnectTo(*emu);
  ASSERT_NE(h, nullptr);
  ASSERT_TRUE(h->SetServo(true).ok());
  ASSERT_TRUE(h->Reference().ok());
  EXPECT_GE(*h->WaveCapacity(), 100000);
  // GIVEN a 1 Hz roll swing of 1 deg, its amplitude ramped in over the first second: 2 s of
  // points, one a servo cycle (1 kHz), the other axes at rest
  constexpr int kPoints = 2000;
  constexpr double kAmplitudeDeg = 1.0;
  std::vector<double> u(kPoints), zero(kPoints, 0.0);
  for (int k = 0; k < kPoints; ++k) {
    const double t = k * 1e-3;
    u[static_cast<size_t>(k)] = kAmplitudeDeg * std::min(1.0, t) * std::sin(2 * M_PI * 1.0 * t);
  }
  for (int axis = 0; axis < 6; ++axis) ASSERT_TRUE(h->UploadWave(axis, axis == 3 ? u : zero).ok()) << axis;
  ASSERT_TRUE(h->ConfigureRecorder(1).ok());
  // WHEN it plays once
  ASSERT_TRUE(h->StartWaves(1).ok());
  // a MOV meanwhile is refused by the controller (73: the wave generator runs)
  EXPECT_EQ(h->Move({1, 0, 0, 0, 0, 0}).code(), StatusCode::kFailedPrecondition);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (*h->RecordedPoints() < kPoints + 200 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  StatusOr<PiHexapod::Recording> r = h->ReadRecording(1, kPoints);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // THEN the recorder's commanded U is the table, point for point (at the 6 decimals DRR? gives),
  EXPECT_DOUBLE_EQ(r->sample_time_s, 1e-3);
  for (int k = 0; k < kPoints; ++k) EXPECT_NEAR(r->commanded[static_cast<size_t>(k)][3], u[static_cast<size_t>(k)], 1e-6) << k;
  // and the measured U (the twin's encoders through forward kinematics) follows it: in the
  // second second the 1 Hz swing's peak within 2 % of 1 deg, and the other axes still.
  double peak = 0.0, other = 0.0;
  for (int k = 1000; k < kPoints; ++k) {
    peak = std::max(peak, std::abs(r->measured[static_cast<size_t>(k)][3]));
    for (const size_t i : {0u, 1u, 2u, 5u}) other = std::max(other, std::abs(r->measured[static_cast<size_t>(k)][i]));
  }
  EXPECT_NEAR(peak, kAmplitudeDeg, 0.02);
  EXPECT_LT(other, 0.05);  // the legs' tracking errors couple a little into the other axes
  // More than was recorded is refused before it is asked (the controller would not answer).
  EXPECT_EQ(h->ReadRecording(1, 100000000).status().code(), StatusCode::kOutOfRange);
  EXPECT_TRUE(h->StopWaves().ok());
}

TEST(PiHexapod, AStalledControllerIsATimeoutAndTheLinkStaysFailed) {
  std::unique_ptr<GcsServer> emu = StartEmulator({"stall@0.3"});
  std::unique_ptr<PiHexapod> h = ConnectTo(*emu, 0.3);
  ASSERT_NE(h, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const StatusOr<gcs::GcsPose> pos = h->Position();
  EXPECT_EQ(pos.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(pos.status().message().find("no answer to POS? within 300 ms"), std::string::npos) << pos.status().message();
  // A late answer is never read as the next one: the link is failed for good.
  EXPECT_EQ(h->Identify().status().code(), StatusCode::kUnavailable);
}

TEST(PiHexapod, ADroppedLinkIsUnavailableNamingTheController) {
  std::unique_ptr<GcsServer> emu = StartEmulator({"disconnect@0.2"});
  std::unique_ptr<PiHexapod> h = ConnectTo(*emu);
  ASSERT_NE(h, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const Status s = h->SetServo(true);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("127.0.0.1:" + std::to_string(emu->port())), std::string::npos) << s.message();
  // and a new connection is refused while the fault lasts
  PiHexapodOptions options;
  options.endpoint = "127.0.0.1:" + std::to_string(emu->port());
  options.timeout_s = 0.3;
  EXPECT_FALSE(PiHexapod::Connect(options).ok());
}

TEST(PiHexapod, AnInjectedControllerErrorBecomesTheCommandsStatus) {
  std::unique_ptr<GcsServer> emu = StartEmulator({"error:1024@0.1"});
  std::unique_ptr<PiHexapod> h = ConnectTo(*emu);
  ASSERT_NE(h, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const Status s = h->SetServo(true);
  EXPECT_EQ(s.code(), StatusCode::kAborted);
  EXPECT_NE(s.message().find("GCS error 1024 (motion error"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("after 'SVO X 1 Y 1 Z 1 U 1 V 1 W 1'"), std::string::npos) << s.message();
}

TEST(PiHexapod, AMalformedEndpointOrNobodyListeningIsAClearError) {
  PiHexapodOptions bad;
  bad.endpoint = "127.0.0.1:";
  EXPECT_EQ(PiHexapod::Connect(bad).status().code(), StatusCode::kInvalidArgument);
  bad.endpoint = "127.0.0.1:1";
  bad.timeout_s = 0.5;
  EXPECT_EQ(PiHexapod::Connect(bad).status().code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace conelab::rig
