// A deterministic random number generator: xoshiro256** seeded through splitmix64, with normal
// deviates by the ziggurat method of Marsaglia and Tsang (2000; 128 layers, index and value taken
// from independent bits of one 64-bit draw). Written out here (not std::normal_distribution,
// whose algorithm differs between standard libraries) so the same seed gives the same numbers on
// every platform. The ziggurat costs a few nanoseconds a deviate: the device models draw six per
// servo cycle. Not thread-safe: one generator per simulated device.
#pragma once

#include <cmath>
#include <cstdint>

namespace conelab {

class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (uint64_t& s : state_) s = SplitMix64(&seed);
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform in (0, 1): never 0, so log() is safe.
  double Uniform() {
    return (static_cast<double>(NextU64() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }

  // Standard normal.
  double Normal() {
    const Ziggurat& z = Tables();
    while (true) {
      const uint64_t bits = NextU64();
      const int i = static_cast<int>(bits & 127);
      const auto h = static_cast<int32_t>(static_cast<uint32_t>(bits >> 32));
      const double x = h * z.w[i];
      if (static_cast<uint32_t>(h < 0 ? -static_cast<int64_t>(h) : h) < z.k[i]) return x;
      if (i == 0) {
        // The tail beyond r, by Marsaglia's exponential method.
        double tx, ty;
        do {
          tx = -std::log(Uniform()) / kR;
          ty = -std::log(Uniform());
        } while (ty + ty < tx * tx);
        return h > 0 ? kR + tx : -kR - tx;
      }
      if (z.f[i] + Uniform() * (z.f[i - 1] - z.f[i]) < std::exp(-0.5 * x * x)) return x;
    }
  }

  // A seed for a sub-stream (device, replicate), derived so that streams do not overlap.
  static uint64_t Derive(uint64_t seed, uint64_t stream) {
    uint64_t s = seed ^ (0x9E3779B97F4A7C15ULL * (stream + 1));
    return SplitMix64(&s);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix64(uint64_t* x) {
    uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  static constexpr double kR = 3.442619855899;  // start of the tail

  struct Ziggurat {
    uint32_t k[128];
    double w[128];
    double f[128];
    Ziggurat() {
      const double m1 = 2147483648.0, v = 9.91256303526217e-3;
      double d = kR, t = d;
      const double q = v / std::exp(-0.5 * d * d);
      k[0] = static_cast<uint32_t>((d / q) * m1);
      k[1] = 0;
      w[0] = q / m1;
      w[127] = d / m1;
      f[0] = 1.0;
      f[127] = std::exp(-0.5 * d * d);
      for (int i = 126; i >= 1; --i) {
        d = std::sqrt(-2.0 * std::log(v / d + std::exp(-0.5 * d * d)));
        k[i + 1] = static_cast<uint32_t>((d / t) * m1);
        t = d;
        f[i] = std::exp(-0.5 * d * d);
        w[i] = d / m1;
      }
    }
  };
  static const Ziggurat& Tables() {
    static const Ziggurat tables;
    return tables;
  }

  uint64_t state_[4];
};

}  // namespace conelab
