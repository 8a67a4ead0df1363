// Fine interpolation of coarse trajectory points by a uniform cubic spline (paper, section 3: the
// motion program makes segment points every few milliseconds, a uniform cubic spline fills in
// every servo cycle).
//
// The spline is the interpolating uniform cubic (Catmull-Rom) spline: it passes through every
// coarse point, is C1, and reproduces polynomials up to degree two exactly. On [t_k, t_k+1] with
// u = (t - t_k) / T and points P0..P3 = p(t_k-1) .. p(t_k+2):
//   p(u) = 1/2 [ 2 P1 + (P2 - P0) u + (2 P0 - 5 P1 + 4 P2 - P3) u^2 + (3 P1 - P0 - 3 P2 + P3) u^3 ]
//
// CoarseFineInterpolator pulls coarse points from a source on demand as time advances (it needs
// one point of look-ahead, which a precomputed motion program always has). Allocation-free; not
// thread-safe.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace conelab {

template <int D>
struct SplineValue {
  Eigen::Matrix<double, D, 1> value;
  Eigen::Matrix<double, D, 1> rate;  // d/dt
};

template <int D>
SplineValue<D> CatmullRom(const Eigen::Matrix<double, D, 1>& p0, const Eigen::Matrix<double, D, 1>& p1,
                          const Eigen::Matrix<double, D, 1>& p2, const Eigen::Matrix<double, D, 1>& p3,
                          double u, double period_s) {
  const Eigen::Matrix<double, D, 1> c1 = p2 - p0;
  const Eigen::Matrix<double, D, 1> c2 = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3;
  const Eigen::Matrix<double, D, 1> c3 = 3.0 * p1 - p0 - 3.0 * p2 + p3;
  SplineValue<D> out;
  out.value = 0.5 * (2.0 * p1 + u * (c1 + u * (c2 + u * c3)));
  out.rate = (0.5 / period_s) * (c1 + u * (2.0 * c2 + 3.0 * u * c3));
  return out;
}

// Source: a callable Eigen::Matrix<double, D, 1>(double t_s) giving the coarse point at a time.
template <int D, typename Source>
class CoarseFineInterpolator {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;

  CoarseFineInterpolator(Source source, double coarse_period_s)
      : source_(std::move(source)), period_(coarse_period_s) {}

  // The fine value at t_s; t_s must not decrease between calls.
  SplineValue<D> Evaluate(double t_s) {
    const long k = static_cast<long>(std::floor(t_s / period_));
    if (!primed_ || k != segment_) Advance(k);
    const double u = t_s / period_ - static_cast<double>(k);
    return CatmullRom<D>(points_[0], points_[1], points_[2], points_[3], u, period_);
  }

 private:
  Vec Point(long k) { return source_(static_cast<double>(k) * period_); }

  void Advance(long k) {
    if (primed_ && k == segment_ + 1) {
      points_[0] = points_[1];
      points_[1] = points_[2];
      points_[2] = points_[3];
      points_[3] = Point(k + 2);
    } else {
      for (int i = 0; i < 4; ++i) points_[i] = Point(k - 1 + i);
    }
    segment_ = k;
    primed_ = true;
  }

  Source source_;
  double period_;
  Vec points_[4];
  long segment_ = 0;
  bool primed_ = false;
};

}  // namespace conelab
