#include "core/math/jet.h"

#include <cmath>

#include <gtest/gtest.h>

namespace conelab::internal {
namespace {

TEST(Jet2, DerivativesOfACompositeFunctionMatchCalculus) {
  // f(t) = sqrt(2 + sin(t^2)) * cos(3t): derivatives written out by hand.
  for (const double t0 : {-1.3, 0.0, 0.4, 2.2}) {
    const Jet2 t = Jet2::Variable(t0);
    const Jet2 f = sqrt(sin(t * t) + 2.0) * cos(3.0 * t);
    const double u = t0 * t0, g = 2 + std::sin(u), r = std::sqrt(g);
    const double gd = 2 * t0 * std::cos(u), gdd = 2 * std::cos(u) - 4 * t0 * t0 * std::sin(u);
    const double rd = gd / (2 * r), rdd = gdd / (2 * r) - gd * gd / (4 * r * r * r);
    const double c = std::cos(3 * t0), cd = -3 * std::sin(3 * t0), cdd = -9 * std::cos(3 * t0);
    EXPECT_NEAR(f.v, r * c, 1e-14);
    EXPECT_NEAR(f.d, rd * c + r * cd, 1e-13);
    EXPECT_NEAR(f.dd, rdd * c + 2 * rd * cd + r * cdd, 1e-12);
  }
}

}  // namespace
}  // namespace conelab::internal
