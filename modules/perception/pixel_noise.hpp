#pragma once
// Seeded Gaussian noise fast enough for every pixel of a 1920 x 1080 frame at 60 Hz.
//
// std::normal_distribution costs tens of ns a sample: tens of ms a full-HD frame, as long as the frame period.
// Here a sample is one of the 4096 quantiles x_i = Phi^-1((i + 1/2) / 4096) of the standard normal, picked by 12
// random bits: 5 samples per 64-bit draw of xorshift64* (Vigna, "An experimental exploration of Marsaglia's
// xorshift generators, scrambled", ACM TOMS 2016), a table look-up and a shift each. The table is rescaled to unit
// variance; it is exactly symmetric (mean 0), each level stands for 1/4096 of the probability, and the outermost
// ones (|x| = 3.7) for the tails beyond them.
// Seeding goes through splitmix64 (Steele, Lea and Flood, OOPSLA 2014), so neighbouring seeds give unrelated
// streams. Same seed, same numbers, on every machine (integer arithmetic and a table built once).
#include <array>
#include <cmath>
#include <cstdint>

namespace agi {

class PixelNoise {
 public:
  static constexpr int kLevels = 4096;

  explicit PixelNoise(std::uint64_t seed = 1) {
    buildTable();
    reseed(seed);
  }

  void reseed(std::uint64_t seed) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull;  // splitmix64
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    state_ = (z ^ (z >> 31)) | 1u;  // xorshift state must not be 0
    bits_ = 0;
    left_ = 0;
  }

  /// One standard normal sample (discretised as above).
  float next() {
    if (left_ == 0) {
      state_ ^= state_ >> 12;
      state_ ^= state_ << 25;
      state_ ^= state_ >> 27;
      bits_ = (state_ * 0x2545F4914F6CDD1Dull) >> 4;  // the high 60 bits are the good ones
      left_ = 5;
    }
    const float x = table_[bits_ & (kLevels - 1)];
    bits_ >>= 12;
    --left_;
    return x;
  }

  const std::array<float, kLevels>& table() const { return table_; }

 private:
  void buildTable() {
    // Phi^-1 by bisection on Phi(x) = erfc(-x / sqrt 2) / 2: set-up only, 60 halvings reach double precision.
    std::array<double, kLevels> q{};
    double sum_sq = 0.0;
    for (int i = 0; i < kLevels / 2; ++i) {
      const double p = (i + 0.5) / kLevels;
      double lo = -10.0, hi = 0.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q[i] = 0.5 * (lo + hi);
      q[kLevels - 1 - i] = -q[i];
      sum_sq += 2.0 * q[i] * q[i];
    }
    const double scale = 1.0 / std::sqrt(sum_sq / kLevels);
    for (int i = 0; i < kLevels; ++i) table_[i] = static_cast<float>(q[i] * scale);
  }

  std::array<float, kLevels> table_{};
  std::uint64_t state_{1};
  std::uint64_t bits_{0};
  int left_{0};
};

}  // namespace agi
