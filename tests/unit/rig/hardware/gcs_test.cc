// GCS 2.0 syntax (rig/hardware/gcs.h) and the emulated controller's state machine, driven in
// process with its clock stepped by hand (deterministic).
#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics/stewart_kinematics.h"
#include "rig/hardware/emu/hexapod_emulator.h"
#include "rig/hardware/gcs.h"

namespace conelab::rig {
namespace {

TEST(Gcs, AnAnswerEndsAtTheFirstLineWithoutASpaceBeforeItsLf) {
  EXPECT_FALSE(gcs::CompleteAnswerLength("X=1 \nY=2 \n").has_value());
  EXPECT_EQ(*gcs::CompleteAnswerLength("X=1 \nY=2\nZ=3\n"), 9u);
  EXPECT_EQ(*gcs::CompleteAnswerLength("0\n"), 2u);
  EXPECT_FALSE(gcs::CompleteAnswerLength("0").has_value());
  EXPECT_EQ(gcs::AnswerLines("X=1 \nY = 2\n"), (std::vector<std::string>{"X=1", "Y = 2"}));
  StatusOr<std::map<std::string, std::string>> items = gcs::ItemValues("X=1.5 \nY = -2\n");
  ASSERT_TRUE(items.ok());
  EXPECT_EQ(items->at("X"), "1.5");
  EXPECT_EQ(items->at("Y"), "-2");
  EXPECT_EQ(gcs::ItemValues("garbage\n").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(gcs::ParseNumber("1e400", "x").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(gcs::ParseInteger("7x", "x").status().code(), StatusCode::kDataLoss);
}

TEST(Gcs, DataRecorderArraysRoundTripAndRefuseRaggedRows) {
  const std::string text = gcs::FormatGcsArray({{"DIM", "2"}, {"SAMPLE_TIME", "0.001"}, {"NAME0", "X actual position"}},
                                               {{1.5, -2}, {0.25, 3}}, 6);
  EXPECT_EQ(text, "# DIM = 2 \n# SAMPLE_TIME = 0.001 \n# NAME0 = X actual position \n# END_HEADER \n"
                  "1.500000 -2.000000 \n0.250000 3.000000\n");
  EXPECT_EQ(*gcs::CompleteAnswerLength(text), text.size());
  StatusOr<gcs::GcsArray> a = gcs::ParseGcsArray(text);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->header.at("NAME0"), "X actual position");
  EXPECT_EQ(a->rows, (std::vector<std::vector<double>>{{1.5, -2}, {0.25, 3}}));
  EXPECT_EQ(gcs::ParseGcsArray("# END_HEADER \n1 2 \n3\n").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(gcs::ParseGcsArray("1 2\n").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(gcs::ParseGcsArray("# DIM = 1 \n2\n").status().code(), StatusCode::kDataLoss);  // no END_HEADER
}

TEST(Gcs, NumbersRoundTripWithoutExponents) {
  for (const double v : {0.0, 1.5, -2.25, 1e-5, 123.456789012345, -0.0}) {
    const std::string text = gcs::Number(v);
    EXPECT_EQ(text.find('e'), std::string::npos) << text;
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
  }
  EXPECT_EQ(gcs::Number(-0.0), "0");
  EXPECT_EQ(gcs::AxisArguments({1, 0, 2.5, 0, -0.5, 0}), "X 1 Y 0 Z 2.5 U 0 V -0.5 W 0");
}

TEST(Gcs, ControllerErrorsBecomeStatusesNamingCommandCodeAndMeaning) {
  const Status s = gcs::ControllerError("MOV X 500\n", gcs::kPositionOutOfLimits);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(s.message(), "hexapod controller: GCS error 7 (position out of limits) after 'MOV X 500'");
  EXPECT_EQ(gcs::ControllerError("MOV", gcs::kMoveWithoutReferenceOrServo).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(gcs::ControllerError("MOV", gcs::kMotionError).code(), StatusCode::kAborted);
  EXPECT_EQ(gcs::ControllerError("XYZ", gcs::kUnknownCommand).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(gcs::ControllerError("FRF", gcs::kControllerBusy).code(), StatusCode::kUnavailable);
  EXPECT_EQ(gcs::ErrorMeaning(99999), "unknown error");
}

TEST(Gcs, APoseRotatesAboutThePivotWhichStaysPut) {
  // GIVEN a pivot 100 mm above the platform origin and a pose tilted about it
  const StewartGeometry g = DefaultGeometry();
  const Eigen::Vector3d pivot_mm(0, 0, 100);
  const gcs::GcsPose gcs_pose = {0, 0, 0, 2.0, -1.5, 0.5};
  const Pose pose = gcs::PoseOfGcs(g, gcs_pose, pivot_mm);
  // THEN the pivot point is where it is at home (a rotation about it leaves it fixed) ...
  const Eigen::Vector3d pivot_home = g.HomePose().p_BP_B + pivot_mm * 1e-3;
  EXPECT_LT((pose.p_BP_B + pose.q_BP * (pivot_mm * 1e-3) - pivot_home).norm(), 1e-12);
  // ... and the conversion round-trips
  const gcs::GcsPose back = gcs::GcsOfPose(g, pose, pivot_mm);
  for (size_t i = 0; i < 6; ++i) EXPECT_NEAR(back[i], gcs_pose[i], 1e-9) << i;
  // A translation alone moves the origin by it, in mm.
  const Pose moved = gcs::PoseOfGcs(g, {1, -2, 3, 0, 0, 0}, pivot_mm);
  EXPECT_LT((moved.p_BP_B - g.HomePose().p_BP_B - Eigen::Vector3d(1e-3, -2e-3, 3e-3)).norm(), 1e-15);
}

// The emulated controller, its servo cycles stepped by the test.
class EmulatorTest : public ::testing::Test {
 protected:
  void Run(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) emu_.Tick();
  }
  int Error() { return std::stoi(emu_.Execute("ERR?")); }
  void Ready() {
    emu_.Execute("SVO X 1 Y 1 Z 1 U 1 V 1 W 1");
    emu_.Execute("FRF X");
    Run(0.6);
    ASSERT_EQ(Error(), 0);
  }
  HexapodEmulator emu_{HexapodEmulatorOptions{}};
};

TEST_F(EmulatorTest, MovesOnlyOnceReferencedWithServoOnAndReportsTheMeasuredPose) {
  EXPECT_EQ(emu_.Execute("MOV X 1"), "");
  EXPECT_EQ(Error(), gcs::kMoveWithoutReferenceOrServo);
  EXPECT_EQ(Error(), 0);  // ERR? cleared it
  emu_.Execute("SVO X 1 Y 1 Z 1 U 1 V 1 W 1");
  emu_.Execute("FRF X");
  EXPECT_EQ(emu_.ExecuteByte(gcs::kReady), std::string(1, static_cast<char>(gcs::kBusyByte)));
  EXPECT_EQ(emu_.Execute("POS?"), "");  // busy: refused, no answer
  EXPECT_EQ(Error(), gcs::kControllerBusy);
  Run(0.6);
  EXPECT_EQ(emu_.ExecuteByte(gcs::kReady), std::string(1, static_cast<char>(gcs::kReadyByte)));
  EXPECT_EQ(emu_.Execute("FRF?"), "X=1 \nY=1 \nZ=1 \nU=1 \nV=1 \nW=1\n");
  // WHEN it moves 2 mm in X at 10 mm/s
  emu_.Execute("MOV X 2 Y 0 Z 0 U 0 V 0 W 0");
  EXPECT_EQ(Error(), 0);
  Run(0.1);
  EXPECT_EQ(emu_.ExecuteByte(gcs::kMotionStatus), "3F\n");
  Run(2.0);
  // THEN it is on target and POS? (the forward kinematics of the twin's encoders) says 2 mm
  EXPECT_EQ(emu_.ExecuteByte(gcs::kMotionStatus), "0\n");
  EXPECT_EQ(emu_.Execute("ONT? X"), "X=1\n");
  StatusOr<std::map<std::string, std::string>> pos = gcs::ItemValues(emu_.Execute("POS?"));
  ASSERT_TRUE(pos.ok());
  EXPECT_NEAR(std::stod(pos->at("X")), 2.0, 1e-3);
  EXPECT_NEAR(std::stod(pos->at("U")), 0.0, 1e-3);
}

TEST_F(EmulatorTest, RefusesWhatTheControllerRefuses) {
  Ready();
  EXPECT_EQ(emu_.Execute("VMO? X 500 Y 0 Z 0 U 0 V 0 W 0"), "0\n");
  EXPECT_EQ(emu_.Execute("VMO? X 5 Y 0 Z 0 U 0 V 0 W 0"), "1\n");
  emu_.Execute("MOV X 500");
  EXPECT_EQ(Error(), gcs::kPositionOutOfLimits);
  emu_.Execute("MOV Q 1");
  EXPECT_EQ(Error(), gcs::kInvalidAxis);
  emu_.Execute("MOV X");
  EXPECT_EQ(Error(), gcs::kWrongParameterCount);
  emu_.Execute("VLS 1000");
  EXPECT_EQ(Error(), gcs::kVelocityOutOfLimits);
  EXPECT_EQ(emu_.Execute("FOO?"), "");
  EXPECT_EQ(Error(), gcs::kUnknownCommand);
  emu_.Execute("MOV U 1");
  Run(0.3);
  emu_.Execute("SPI R 0 S 0 T 50");  // while U is not 0
  EXPECT_EQ(Error(), gcs::kPivotNotSettable);
  emu_.Execute("HLT");
  EXPECT_EQ(Error(), gcs::kStopped);
}

TEST_F(EmulatorTest, APivotChangeKeepsThePlatformWhereItIs) {
  Ready();
  emu_.Execute("MOV X 1 Y 0 Z 2 U 0 V 0 W 0");
  Run(0.6);
  const std::string before = emu_.Execute("POS?");
  emu_.Execute("SPI R 0 S 0 T 100");
  EXPECT_EQ(Error(), 0);
  EXPECT_EQ(emu_.Execute("SPI?"), "R=0.000000 \nS=0.000000 \nT=100.000000\n");
  Run(0.1);
  // With no rotation the pivot does not change a pose's X Y Z.
  StatusOr<std::map<std::string, std::string>> a = gcs::ItemValues(before), b = gcs::ItemValues(emu_.Execute("POS?"));
  for (const char* axis : gcs::kAxes) EXPECT_NEAR(std::stod(a->at(axis)), std::stod(b->at(axis)), 1e-3) << axis;
}

TEST(EmulatorFaults, ParseAndStrikeAtTheirTime) {
  EXPECT_EQ(ParseEmulatorFault("error:7@1.5")->code, 7);
  EXPECT_EQ(ParseEmulatorFault("stall@2")->kind, EmulatorFaultKind::kStall);
  EXPECT_EQ(ParseEmulatorFault("boom@1").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseEmulatorFault("stall").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseEmulatorFault("stall@-1").status().code(), StatusCode::kInvalidArgument);
  HexapodEmulatorOptions options;
  options.faults = {*ParseEmulatorFault("unreachable@1"), *ParseEmulatorFault("error:17@1"),
                    *ParseEmulatorFault("stall@2")};
  HexapodEmulator emu(options);
  EXPECT_EQ(emu.Execute("VMO? X 1 Y 0 Z 0 U 0 V 0 W 0"), "1\n");
  for (int i = 0; i < 1100; ++i) emu.Tick();
  EXPECT_EQ(emu.Execute("VMO? X 1 Y 0 Z 0 U 0 V 0 W 0"), "0\n");
  emu.Execute("VLS 5");
  EXPECT_EQ(emu.Execute("ERR?"), "17\n");
  for (int i = 0; i < 1000; ++i) emu.Tick();
  EXPECT_TRUE(emu.stalled());
  EXPECT_EQ(emu.Execute("ERR?"), "");
}

TEST(EmulatorFaults, AFollowingErrorStopsAMovingPlatformWithItsServoOff) {
  HexapodEmulatorOptions options;
  options.faults = {*ParseEmulatorFault("following-error@0.7")};
  HexapodEmulator emu(options);
  emu.Execute("SVO X 1 Y 1 Z 1 U 1 V 1 W 1");
  emu.Execute("FRF X");
  for (int i = 0; i < 600; ++i) emu.Tick();
  emu.Execute("MOV X 5");
  for (int i = 0; i < 300; ++i) emu.Tick();
  EXPECT_EQ(emu.Execute("ERR?"), "1024\n");
  EXPECT_EQ(emu.Execute("SVO? X"), "X=0\n");
}

}  // namespace
}  // namespace conelab::rig
