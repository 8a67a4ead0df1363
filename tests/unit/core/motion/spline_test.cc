#include "core/motion/spline.h"

#include <cmath>

#include <gtest/gtest.h>

namespace conelab {
namespace {

using Vec1 = Eigen::Matrix<double, 1, 1>;

TEST(CoarseFineInterpolator, PassesThroughTheCoarsePointsAndReproducesQuadratics) {
  // A quadratic is reproduced exactly by the Catmull-Rom spline, value and rate.
  auto quadratic = [](double t) { return Vec1(1.0 + 2.0 * t - 3.0 * t * t); };
  CoarseFineInterpolator<1, decltype(quadratic)> spline(quadratic, 0.004);
  for (double t = 0.0; t < 0.2; t += 0.001) {
    const SplineValue<1> v = spline.Evaluate(t);
    EXPECT_NEAR(v.value[0], quadratic(t)[0], 1e-12);
    EXPECT_NEAR(v.rate[0], 2.0 - 6.0 * t, 1e-9);
  }
}

TEST(CoarseFineInterpolator, InterpolatesASineToTheSplinesOrder) {
  // Error of a C1 cubic interpolant of sin(wt) with knot spacing h: O((w h)^4)-ish, tiny at
  // 4 Hz with 4 ms knots.
  const double w = 2 * 3.141592653589793 * 4.0;
  auto sine = [&](double t) { return Vec1(std::sin(w * t)); };
  CoarseFineInterpolator<1, decltype(sine)> spline(sine, 0.004);
  double worst = 0;
  for (double t = 0.0; t < 1.0; t += 0.001) {
    worst = std::max(worst, std::fabs(spline.Evaluate(t).value[0] - std::sin(w * t)));
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_NEAR(spline.Evaluate(0.008).value[0], std::sin(w * 0.008), 1e-15);  // on a knot
}

}  // namespace
}  // namespace conelab
