#include "core/analysis/multisine_fit.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "core/analysis/statistics.h"
#include "core/common/demand.h"
#include "core/math/units.h"

namespace conelab {
namespace {

// Parameter layout: offset, drift (time scaled to [-1, 1] over the window), then sin and cos of
// each frequency: the first 2 + 2k parameters are the model with the first k frequencies.
constexpr int kOffset = 0;
constexpr int kDrift = 1;
constexpr int SinIndex(int k) { return 2 + 2 * k; }

// Fewer samples per block than this and blocks are merged (the block means would be noise).
constexpr int kMinSamplesPerBlock = 8;
// An optional component stays in the model while no watched parameter's variance (the drift, the
// required sinusoids) is more than this times what it is without the optional components: a
// component the window cannot tell from them costs more than the leak it prevents.
constexpr double kMaxInflation = 4.0;
// A noise term enters the model only when it lowers the Allan fit's chi-square by this much: with
// 4 the random walk was left out of many short windows of a device whose error is one, and
// single runs understated their drift by half (0.52 of the scatter over seeds at 2 Hz, 2.5 s);
// with 2, 0.69, at the price of stating white noise's drift 1.5 times its scatter.
constexpr double kModelChoiceChi2 = 2.0;

// The residuals' noise model from the Allan variance of their block means e (block length
// delta_s): AVAR(tau) = q / tau + D tau / 3 (white noise of density^2 q, a random walk of
// diffusion D). Sets *q and *d; false when there are too few blocks for an Allan variance (or
// the residuals are exactly zero).
bool IdentifyNoise(const Eigen::VectorXd& e, double delta_s, double* q, double* d) {
  *q = 0.0;
  *d = 0.0;
  const int n = static_cast<int>(e.size());
  struct Point {
    double tau, avar, weight;
  };
  std::vector<Point> points;
  for (int m = 1; 2 * m <= n / 4; m *= 2) {
    const double avar = OverlappingAllanVariance(e.data(), static_cast<size_t>(n),
                                                 static_cast<size_t>(m));
    const double dof = std::max(1.0, static_cast<double>(n) / m - 1.0);
    if (avar > 0.0) points.push_back({m * delta_s, avar, dof / (avar * avar)});
  }
  if (points.empty()) return false;
  // Weighted least squares of avar on the columns u = 1/tau (white) and v = tau/3 (walk).
  double uu = 0, uv = 0, vv = 0, ua = 0, va = 0;
  for (const Point& p : points) {
    const double u = 1.0 / p.tau, v = p.tau / 3.0;
    uu += p.weight * u * u, uv += p.weight * u * v, vv += p.weight * v * v;
    ua += p.weight * u * p.avar, va += p.weight * v * p.avar;
  }
  auto chi2 = [&](double qq, double dd) {
    double s = 0.0;
    for (const Point& p : points) {
      const double r = qq / p.tau + dd * p.tau / 3.0 - p.avar;
      s += p.weight * r * r;
    }
    return s;
  };
  const double q_white = ua / uu, d_walk = va / vv;
  double best_q = q_white, best_d = 0.0, best = chi2(q_white, 0.0);
  const double white_chi2 = best;
  auto consider = [&](double qq, double dd) {
    if (!(qq >= 0.0 && dd >= 0.0)) return;
    const double c = chi2(qq, dd);
    if (c <= white_chi2 - kModelChoiceChi2 && c < best) best_q = qq, best_d = dd, best = c;
  };
  consider(0.0, d_walk);
  const double det = uu * vv - uv * uv;
  if (det > 0.0) consider((ua * vv - uv * va) / det, (uu * va - uv * ua) / det);
  *q = best_q;
  *d = best_d;
  return true;
}

}  // namespace

std::vector<double> MotionComponents(const std::vector<double>& axis_frequencies_hz,
                                     double window_s) {
  CONELAB_DEMAND(window_s > 0.0);
  const double resolution = 1.0 / window_s;
  std::vector<double> out;
  auto add = [&](double f) {
    f = std::fabs(f);
    if (f < resolution) return;
    for (const double g : out) {
      if (std::fabs(f - g) < resolution) return;
    }
    if (out.size() < static_cast<size_t>(MultiSineFitter::kMaxFrequencies)) out.push_back(f);
  };
  for (const double f : axis_frequencies_hz) add(f);
  const double f1 = axis_frequencies_hz.empty() ? 0.0 : axis_frequencies_hz.front();
  const double f2 = axis_frequencies_hz.size() > 1 ? axis_frequencies_hz[1] : f1;
  for (const int order : {2, 3}) {
    for (const double f : axis_frequencies_hz) add(order * f);
    for (int m = 1; m < order; ++m) {
      const int n = order - m;
      add(m * f1 + n * f2);
      add(m * f1 - n * f2);
    }
  }
  return out;
}

MultiSineFitter::MultiSineFitter(const std::vector<double>& frequencies_hz, int required,
                                 int channels, double window_start_s, double window_end_s,
                                 bool probes)
    : frequencies_hz_(frequencies_hz),
      required_(required),
      components_(static_cast<int>(frequencies_hz.size())),
      channels_(channels),
      start_(window_start_s),
      end_(window_end_s),
      t_mid_(0.5 * (window_start_s + window_end_s)),
      half_width_(0.5 * (window_end_s - window_start_s)),
      block_count_(Eigen::VectorXi::Zero(kBlocks)) {
  CONELAB_DEMAND(!frequencies_hz.empty() &&
                 frequencies_hz.size() <= static_cast<size_t>(kMaxFrequencies));
  CONELAB_DEMAND(required >= 1 && required <= static_cast<int>(frequencies_hz.size()));
  CONELAB_DEMAND(channels >= 1 && channels <= kMaxChannels);
  CONELAB_DEMAND(window_end_s > window_start_s);
  for (const double f : frequencies_hz) CONELAB_DEMAND(f > 0.0 && std::isfinite(f));
  if (probes) {
    // Pairs f -+ k/T for k = 2, 3, ...: clear of the fundamental's own leakage (k = 1), of zero
    // and of every component, until each required frequency has its pairs.
    const double resolution = 1.0 / (window_end_s - window_start_s);
    auto clear = [&](double g) {
      if (g < resolution) return false;
      for (const double f : frequencies_hz_) {
        if (std::fabs(f - g) < 1.5 * resolution) return false;
      }
      return true;
    };
    probe_of_.resize(static_cast<size_t>(required));
    for (int j = 0; j < required; ++j) {
      const double f = frequencies_hz[static_cast<size_t>(j)];
      std::vector<int>& pairs = probe_of_[static_cast<size_t>(j)];
      for (int k = 2; k < 12 && static_cast<int>(pairs.size()) < kProbesPerFrequency; ++k) {
        const double below = f - k * resolution, above = f + k * resolution;
        if (!clear(below) || !clear(above)) continue;
        pairs.push_back(static_cast<int>(frequencies_hz_.size()));
        frequencies_hz_.push_back(below);
        pairs.push_back(static_cast<int>(frequencies_hz_.size()));
        frequencies_hz_.push_back(above);
      }
    }
  }
  for (const double f : frequencies_hz_) omega_.push_back(AngularFrequency(f));
  normal_.setZero(params(), params());
  rhs_.setZero(params(), channels);
  block_basis_.setZero(params(), kBlocks);
  block_y_.setZero(channels, kBlocks);
}

void MultiSineFitter::Basis(double t_s, Vector* basis) {
  basis->resize(params());
  (*basis)[kOffset] = 1.0;
  (*basis)[kDrift] = (t_s - t_mid_) / half_width_;
  // Samples on a regular grid (a servo cycle, a device's output rate) advance every phasor by
  // the same rotation: a complex product instead of a sine and a cosine per frequency. Exact
  // values every kReseed samples and whenever the step changes keep the error below 1e-12.
  const size_t k = omega_.size();
  const double step = t_s - last_t_s_;
  const bool regular = phasor_.size() == k && since_exact_ < kReseed &&
                       std::fabs(step - step_s_) <= 1e-12 * std::max(1.0, std::fabs(t_s));
  if (regular) {
    for (size_t j = 0; j < k; ++j) phasor_[j] *= rotation_[j];
    ++since_exact_;
  } else {
    phasor_.resize(k);
    for (size_t j = 0; j < k; ++j) {
      phasor_[j] = std::complex<double>(std::cos(omega_[j] * t_s), std::sin(omega_[j] * t_s));
    }
    since_exact_ = 0;
    if (std::fabs(step - step_s_) > 1e-12 * std::max(1.0, std::fabs(t_s))) {
      // A new step: the rotation it makes, used from the next sample on if it repeats.
      step_s_ = step;
      rotation_.resize(k);
      for (size_t j = 0; j < k; ++j) {
        rotation_[j] = std::complex<double>(std::cos(omega_[j] * step), std::sin(omega_[j] * step));
      }
    }
  }
  last_t_s_ = t_s;
  for (size_t j = 0; j < k; ++j) {
    (*basis)[SinIndex(static_cast<int>(j))] = phasor_[j].imag();
    (*basis)[SinIndex(static_cast<int>(j)) + 1] = phasor_[j].real();
  }
}

void MultiSineFitter::Add(double t_s, const double* y) {
  bool finite = std::isfinite(t_s);
  for (int c = 0; c < channels_; ++c) finite = finite && std::isfinite(y[c]);
  if (!finite) {
    ++non_finite_;  // a device's garbage must not become a figure: Solve refuses
    return;
  }
  if (!(t_s >= start_ && t_s <= end_)) return;
  Vector basis;
  Basis(t_s, &basis);
  // The lower triangle of the normal matrix (a plain loop: for these few parameters it is several
  // times faster than Eigen's general rank update).
  const int p = params();
  for (int j = 0; j < p; ++j) {
    const double bj = basis[j];
    for (int i = j; i < p; ++i) normal_(i, j) += basis[i] * bj;
  }
  const int block = std::min(kBlocks - 1, static_cast<int>((t_s - start_) / (end_ - start_) *
                                                           kBlocks));
  ++block_count_[block];
  block_basis_.col(block) += basis;
  for (int c = 0; c < channels_; ++c) {
    rhs_.col(c) += y[c] * basis;
    sum_y2_[c] += y[c] * y[c];
    block_y_(c, block) += y[c];
  }
  ++count_;
}

bool MultiSineFitter::ProbeNoise(int j, const std::vector<bool>& active, const Eigen::VectorXd& x,
                                 double* amplitude_var, double* phase_var, int* pairs_used) const {
  if (static_cast<size_t>(j) >= probe_of_.size()) return false;
  // The carrier's phasor (y = Im[Z e^{iwt}], Z = a + ib) and each pair's sidebands rotated into
  // it: amplitude noise makes sidebands u = conj(l), phase noise u = -conj(l).
  using Complex = std::complex<double>;
  const Complex carrier(x[SinIndex(j)], x[SinIndex(j) + 1]);
  if (!(std::abs(carrier) > 0.0)) return false;
  const Complex rotate = std::conj(carrier) / std::abs(carrier);
  const std::vector<int>& pairs = probe_of_[static_cast<size_t>(j)];
  double am = 0.0, pm = 0.0;
  int n = 0;
  for (size_t p = 0; p + 1 < pairs.size(); p += 2) {
    if (!active[static_cast<size_t>(pairs[p])] || !active[static_cast<size_t>(pairs[p + 1])]) {
      continue;
    }
    const int lo = SinIndex(pairs[p]), hi = SinIndex(pairs[p + 1]);
    const Complex l = Complex(x[lo], x[lo + 1]) * rotate, u = Complex(x[hi], x[hi + 1]) * rotate;
    am += std::norm(u + std::conj(l)) / 4.0;
    pm += std::norm(u - std::conj(l)) / 4.0;
    ++n;
  }
  if (n < 2) return false;
  *amplitude_var = am / n;
  *phase_var = pm / n;
  *pairs_used = n;
  return true;
}

bool MultiSineFitter::InverseOf(const Eigen::MatrixXd& full, const std::vector<bool>& active,
                                Eigen::MatrixXd* inverse) const {
  std::vector<int> index = {kOffset, kDrift};
  for (size_t j = 0; j < active.size(); ++j) {
    if (!active[j]) continue;
    index.push_back(SinIndex(static_cast<int>(j)));
    index.push_back(SinIndex(static_cast<int>(j)) + 1);
  }
  const Eigen::MatrixXd sub = full(index, index);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(sub);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
  const Eigen::MatrixXd sub_inverse =
      ldlt.solve(Eigen::MatrixXd::Identity(sub.rows(), sub.cols()));
  inverse->setZero(params(), params());
  (*inverse)(index, index) = sub_inverse;
  return true;
}

bool MultiSineFitter::SelectComponents(const Eigen::MatrixXd& full, std::vector<bool>* active,
                                       Eigen::MatrixXd* inverse) const {
  const size_t k = omega_.size();
  // The parameters the optional components must not spoil: the drift and the required sinusoids.
  std::vector<int> watched = {kDrift};
  for (int j = 0; j < required_; ++j) watched.push_back(SinIndex(j)), watched.push_back(SinIndex(j) + 1);
  std::vector<bool> minimal(k, false);
  std::fill(minimal.begin(), minimal.begin() + required_, true);
  Eigen::MatrixXd base;
  if (!InverseOf(full, minimal, &base)) return false;
  // The worst variance inflation of a watched parameter with `set` (infinite when singular).
  auto inflation = [&](const std::vector<bool>& set, Eigen::MatrixXd* inv) {
    if (!InverseOf(full, set, inv)) return std::numeric_limits<double>::infinity();
    double worst = 1.0;
    for (const int i : watched) worst = std::max(worst, (*inv)(i, i) / base(i, i));
    return worst;
  };
  *active = std::vector<bool>(k, true);
  double current = inflation(*active, inverse);
  // Greedy: drop the optional component whose absence helps most, until the watched parameters'
  // variances are within kMaxInflation of the minimal model's.
  while (current > kMaxInflation) {
    double best = std::numeric_limits<double>::infinity();
    size_t drop = k;
    Eigen::MatrixXd trial;
    for (size_t j = static_cast<size_t>(required_); j < k; ++j) {
      if (!(*active)[j]) continue;
      (*active)[j] = false;
      const double value = inflation(*active, &trial);
      (*active)[j] = true;
      if (value < best || drop == k) best = value, drop = j;  // singular all: the last one
    }
    if (drop == k) break;
    (*active)[drop] = false;
    current = inflation(*active, inverse);
  }
  return std::isfinite(current);
}

StatusOr<MultiSineFit> MultiSineFitter::Solve() const {
  if (non_finite_ > 0) {
    return FailedPrecondition(std::to_string(non_finite_) +
                              " samples were not finite numbers (time or value)");
  }
  if (count_ < 8) {
    return FailedPrecondition("sine fit needs at least 8 samples in its window, got " +
                              std::to_string(count_));
  }
  // The model: every component the window can tell from the drift and from the required
  // sinusoids (SelectComponents), solved in the full parameter space (dropped ones are zero).
  const Eigen::MatrixXd full = Matrix(normal_.selfadjointView<Eigen::Lower>());
  std::vector<bool> active;
  Eigen::MatrixXd a_inv;
  if (!SelectComponents(full, &active, &a_inv)) {
    return FailedPrecondition("sine fit is singular: the window is too short for the frequencies");
  }
  const int p = params();
  const Eigen::MatrixXd x = a_inv * rhs_;
  // Blocks merged until each holds enough samples on average.
  int group = 1;
  while (group < kBlocks && count_ / (kBlocks / group) < kMinSamplesPerBlock) group *= 2;
  const int blocks = kBlocks / group;
  const double delta_s = (end_ - start_) / blocks;
  Eigen::VectorXi n = Eigen::VectorXi::Zero(blocks);
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(p, blocks), y = Eigen::MatrixXd::Zero(channels_, blocks);
  for (int b = 0; b < kBlocks; ++b) {
    n[b / group] += block_count_[b];
    s.col(b / group) += block_basis_.col(b);
    y.col(b / group) += block_y_.col(b);
  }
  // The random walk's covariance K_ij = min(t_i, t_j) (from the window's start) seen through the
  // fit: A^-1 S K S' A^-1, with K S by prefix sums.
  Eigen::MatrixXd ks = Eigen::MatrixXd::Zero(p, blocks);
  {
    Eigen::VectorXd below = Eigen::VectorXd::Zero(p), above = s.rowwise().sum();
    for (int b = 0; b < blocks; ++b) {
      const double t = (b + 0.5) * delta_s;
      below += t * s.col(b);
      above -= s.col(b);
      ks.col(b) = below + t * above;
    }
  }
  const Eigen::MatrixXd walk = a_inv * (s * ks.transpose()) * a_inv;
  const double sample_rate = count_ / (end_ - start_);

  MultiSineFit fit;
  fit.samples = count_;
  fit.frequencies_fitted = static_cast<int>(
      std::count(active.begin(), active.begin() + components_, true));
  for (int c = 0; c < channels_; ++c) {
    const Eigen::VectorXd xc = x.col(c);
    ChannelEstimate ch;
    Eigen::VectorXd e(blocks);
    int filled = 0;
    for (int b = 0; b < blocks; ++b) {
      if (n[b] > 0) e[filled++] = (y(c, b) - s.col(b).dot(xc)) / n[b];
    }
    e.conservativeResize(filled);
    double q = 0.0, d = 0.0;
    // Residual from the normal equations: |y - Bx|^2 = y'y - x'B'y.
    const double sse = std::max(0.0, sum_y2_[c] - xc.dot(rhs_.col(c)));
    if (!IdentifyNoise(e, delta_s, &q, &d)) {
      // Too few samples for a noise model: their residual as white noise (an underestimate if
      // it is correlated, but not the zero a missing model would give).
      const int fitted = 2 + 2 * static_cast<int>(std::count(active.begin(), active.end(), true));
      q = sse / std::max(1, count_ - fitted) / sample_rate;
    }
    ch.white_density = std::sqrt(q);
    ch.walk_diffusion = d;
    const Eigen::MatrixXd cov = q * sample_rate * a_inv + d * walk;
    ch.offset = xc[kOffset];
    ch.offset_u = std::sqrt(std::max(0.0, cov(kOffset, kOffset)));
    ch.drift_per_s = xc[kDrift] / half_width_;
    ch.drift_u_per_s = std::sqrt(std::max(0.0, cov(kDrift, kDrift))) / half_width_;
    for (int j = 0; j < components_; ++j) {
      const int i = SinIndex(j);
      const double a = xc[i], bb = xc[i + 1];
      SineEstimate sine;
      sine.amplitude = std::hypot(a, bb);
      sine.phase_rad = std::atan2(bb, a);
      double amplitude_var = 0.0, phase_var = 0.0;
      int pairs = 0;
      if (ProbeNoise(j, active, xc, &amplitude_var, &phase_var, &pairs)) {
        sine.amplitude_u = std::sqrt(amplitude_var);
        sine.phase_u_rad = std::sqrt(phase_var) / sine.amplitude;
        sine.noise_dof = 2.0 * pairs;
      } else if (sine.amplitude > 0.0) {
        const Eigen::Matrix2d c2 = cov.block<2, 2>(i, i);
        const Eigen::Vector2d ga(a / sine.amplitude, bb / sine.amplitude);
        const Eigen::Vector2d gp(-bb, a);
        sine.amplitude_u = std::sqrt(std::max(0.0, ga.dot(c2 * ga)));
        sine.phase_u_rad =
            std::sqrt(std::max(0.0, gp.dot(c2 * gp))) / (sine.amplitude * sine.amplitude);
      }
      ch.sines.push_back(sine);
    }
    ch.residual_rms = std::sqrt(sse / count_);
    fit.channels.push_back(std::move(ch));
  }
  return fit;
}

}  // namespace conelab
