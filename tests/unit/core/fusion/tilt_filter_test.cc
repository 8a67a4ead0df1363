#include "core/fusion/tilt_filter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "core/math/random.h"
#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab {
namespace {

ImuSample StaticSample(double roll, double pitch, const Eigen::Vector3d& gyro_bias, Rng* rng,
                       double t) {
  const Eigen::Quaterniond q = QuaternionFromEulerZyx({roll, pitch, 0.3});
  ImuSample s;
  s.t_s = t;
  s.specific_force_m_s2 = q.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity_m_s2);
  for (int k = 0; k < 3; ++k) s.specific_force_m_s2[k] += 0.01 * rng->Normal();
  s.angular_rate_rad_s = gyro_bias;
  for (int k = 0; k < 3; ++k) s.angular_rate_rad_s[k] += 1e-3 * rng->Normal();
  return s;
}

TEST(AccelerometerTilt, InvertsGravity) {
  const Eigen::Quaterniond q = QuaternionFromEulerZyx({0.2, -0.3, 1.0});
  const TiltEstimate t = AccelerometerTilt(q.conjugate() * Eigen::Vector3d(0, 0, 9.8));
  EXPECT_NEAR(t.roll_rad, 0.2, 1e-12);
  EXPECT_NEAR(t.pitch_rad, -0.3, 1e-12);
}

TEST(TiltFilters, ConvergeToAStaticTiltDespiteAGyroBias) {
  const double roll = DegToRad(3.0), pitch = DegToRad(-2.0);
  const Eigen::Vector3d bias(0.002, -0.001, 0.0015);
  KalmanTiltFilter kalman{KalmanTiltParams{}};
  ComplementaryTiltFilter complementary{ComplementaryTiltParams{}};
  MahonyTiltFilter mahony{MahonyTiltParams{}};
  auto run = [&](TiltFilter* f) {
    Rng rng(3);
    for (int k = 0; k < 200 * 120; ++k) f->Update(StaticSample(roll, pitch, bias, &rng, k / 200.0), 1.0 / 200);
  };
  // The bias-estimating filters converge to the true tilt.
  for (TiltFilter* f : std::initializer_list<TiltFilter*>{&kalman, &mahony}) {
    run(f);
    EXPECT_NEAR(f->Tilt().roll_rad, roll, DegToRad(0.02));
    EXPECT_NEAR(f->Tilt().pitch_rad, pitch, DegToRad(0.02));
  }
  // The complementary filter has no bias state: its steady error is the Euler-angle rate the
  // bias produces times the time constant (tau = 1 s), e.g. pitch: (b_y cos roll - b_z sin roll).
  run(&complementary);
  const double roll_rate = bias.x() + (bias.y() * std::sin(roll) + bias.z() * std::cos(roll)) * std::tan(pitch);
  const double pitch_rate = bias.y() * std::cos(roll) - bias.z() * std::sin(roll);
  EXPECT_NEAR(complementary.Tilt().roll_rad - roll, roll_rate * 1.0, 0.1 * std::fabs(roll_rate));
  EXPECT_NEAR(complementary.Tilt().pitch_rad - pitch, pitch_rate * 1.0, 0.1 * std::fabs(pitch_rate));
  // The Kalman filter has learnt the x and y gyro biases.
  EXPECT_NEAR(kalman.gyro_bias().x(), bias.x(), 2e-4);
  EXPECT_NEAR(kalman.gyro_bias().y(), bias.y(), 2e-4);
}

TEST(KalmanTiltFilter, CovarianceStaysSymmetricPositiveSemidefiniteUnderRandomMotion) {
  // GIVEN seeded random rates and accelerations, including large dynamic ones
  Rng rng(11);
  KalmanTiltFilter kf{KalmanTiltParams{}};
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d w(0.5 * rng.Normal(), 0.5 * rng.Normal(), 0.5 * rng.Normal());
    q = (q * QuaternionExp(w / 200.0)).normalized();
    ImuSample s;
    s.angular_rate_rad_s = w;
    s.specific_force_m_s2 = q.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity_m_s2) +
                            Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    kf.Update(s, 1.0 / 200);
    // THEN P stays symmetric with no negative eigenvalue, and the state finite and unit
    const auto& P = kf.covariance();
    ASSERT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    if (k % 100 == 0) {
      const Eigen::SelfAdjointEigenSolver<KalmanTiltFilter::Matrix6d> eig(P);
      ASSERT_GE(eig.eigenvalues().minCoeff(), -1e-15);
    }
    ASSERT_NEAR(kf.up().norm(), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace conelab
