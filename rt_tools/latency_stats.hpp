#pragma once
// Latency statistics for the real-time loop: wake-up latency (actual wake-up minus the deadline on the absolute
// timeline) and compute time of a tick, as durations in nanoseconds of CLOCK_MONOTONIC.
//
// Two stores, both sized at construction so that record() never allocates:
//   - a sample array of `capacity` int64_t [ns]: exact percentiles and a raw CSV while it has room;
//   - a histogram of 1 us bins over [0, limit) us plus one overflow bin: bounded memory for runs of hours, and the
//     same shape as cyclictest's histogram (rt-tests), so the two distributions compare bin by bin.
// When the sample array is full, record() goes on counting into the histogram and the exact min/max/mean; the
// summary then takes its percentiles from the histogram (1 us resolution) and says so (LatencyStats::exact).
//
// Percentiles are nearest-rank: for N samples sorted ascending x_1 <= ... <= x_N, the p-th percentile is x_r with
// r = ceil(p / 100 * N), r clamped to [1, N]. It is always one of the recorded values (no interpolation), as in
// cyclictest-style reports. From the histogram, the value is the lower edge of the bin holding rank r (cyclictest
// truncates its samples to whole microseconds the same way); a rank in the overflow bin reports the limit, which
// is then a lower bound (LatencyStats::beyond_histogram says how many samples lie there).
//
// "Over 100 us" and "over 1 ms" count samples >= the threshold: with 1 us bins this is exact for both stores.
//
// Thread-safety: one writer (the RT thread) calls record(); everything else (summarize, CSV, ascii histogram) runs
// on a non-RT thread after the writer has stopped, or after a synchronisation that orders the writes before the
// reads (thread join, a release/acquire flag). There is no internal locking, by design.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace agi::rt {

inline constexpr std::int64_t kNsPerUs = 1000;
inline constexpr std::int64_t kDefaultHistogramLimitUs = 10000;  // 10 ms: above the hypervisor stalls seen here

/// Summary of a latency distribution. All durations in nanoseconds.
struct LatencyStats {
  std::uint64_t count = 0;            ///< samples recorded
  std::int64_t min_ns = 0;
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t p999_ns = 0;           ///< 99.9th percentile
  std::int64_t max_ns = 0;
  double mean_ns = 0.0;
  std::uint64_t over_100us = 0;       ///< samples >= 100 us
  std::uint64_t over_1ms = 0;         ///< samples >= 1 ms
  std::uint64_t beyond_histogram = 0; ///< samples >= the histogram limit (only matters when !exact)
  std::int64_t histogram_limit_ns = 0;
  bool exact = true;                  ///< percentiles from every sample (true) or from 1 us histogram bins (false)

  /// One aligned line in microseconds: "<label> n=... min=... p50=... p99=... p99.9=... max=... mean=... >=100us=...".
  std::string toText(const std::string& label) const;
  /// One line of JSON: {"count":..,"min_us":..,"p50_us":..,"p99_us":..,"p999_us":..,"max_us":..,"mean_us":..,
  /// "over_100us":..,"over_1ms":..,"beyond_histogram":..,"exact":..}.
  std::string toJson() const;
};

/// Counts of durations in 1 us bins [i, i+1) us for i in [0, limit_us), plus one overflow bin for >= limit_us.
/// Negative durations (a clock read before the deadline) count in bin 0.
class LatencyHistogram {
 public:
  explicit LatencyHistogram(std::int64_t limit_us = kDefaultHistogramLimitUs);

  /// RT-safe: O(1), no allocation.
  void add(std::int64_t ns) noexcept;
  /// Adds n samples to bin `us` (overflow when us >= limit). For histograms read from other tools.
  void addToBin(std::int64_t us, std::uint64_t n) noexcept;
  void addOverflow(std::uint64_t n) noexcept { overflow_ += n; total_ += n; }
  void clear() noexcept;

  std::int64_t limitUs() const noexcept { return static_cast<std::int64_t>(bins_.size()); }
  std::size_t binCount() const noexcept { return bins_.size(); }
  std::uint64_t bin(std::size_t i) const noexcept { return bins_[i]; }
  std::uint64_t overflow() const noexcept { return overflow_; }
  std::uint64_t total() const noexcept { return total_; }

  /// Nearest-rank percentile (p in [0, 100]) in ns: the lower edge of the bin holding the rank; the limit when the
  /// rank lies in the overflow bin. 0 when empty.
  std::int64_t percentileNs(double p) const noexcept;
  /// Samples >= threshold_ns, counting whole bins from ceil(threshold / 1 us): exact for whole microseconds.
  std::uint64_t countAtOrAbove(std::int64_t threshold_ns) const noexcept;

 private:
  std::vector<std::uint64_t> bins_;
  std::uint64_t overflow_ = 0;
  std::uint64_t total_ = 0;
};

/// Nearest-rank percentile of an ascending-sorted, non-empty sequence (see the file comment).
std::int64_t nearestRankPercentile(std::span<const std::int64_t> sorted, double p) noexcept;

/// Summary from a histogram alone, with exact extremes and mean known from elsewhere (e.g. cyclictest's own
/// Min/Avg/Max lines). exact = false.
LatencyStats summarizeHistogram(const LatencyHistogram& h, std::int64_t min_ns, std::int64_t max_ns, double mean_ns);

/// Fixed-capacity recorder of durations for the RT thread. Memory is allocated and touched (zero-filled) in the
/// constructor so that, under mlockall, record() takes no page fault either.
class LatencyRecorder {
 public:
  /// capacity: samples kept for exact percentiles and the raw CSV (0 = histogram only).
  explicit LatencyRecorder(std::size_t capacity, std::int64_t histogram_limit_us = kDefaultHistogramLimitUs);

  /// RT-safe: O(1), no allocation, never fails. Beyond capacity the sample is still counted (histogram, min, max,
  /// mean) and droppedSamples() grows.
  void record(std::int64_t ns) noexcept;
  /// Forgets every sample; keeps the memory.
  void reset() noexcept;

  std::uint64_t count() const noexcept { return count_; }
  std::size_t capacity() const noexcept { return samples_.size(); }
  /// Samples held in the array (the first min(count, capacity) recorded), in recording order.
  std::span<const std::int64_t> samples() const noexcept;
  /// Samples counted but not stored because the array was full.
  std::uint64_t droppedSamples() const noexcept { return count_ - samples().size(); }
  const LatencyHistogram& histogram() const noexcept { return histogram_; }

  /// Non-RT (allocates a sorted copy): exact percentiles when nothing was dropped, else from the histogram.
  LatencyStats summarize() const;

  /// CSV "index,latency_ns" of the stored samples, in recording order. False (and `error`) when it cannot write.
  bool writeSamplesCsv(const std::string& path, std::string& error) const;

 private:
  std::vector<std::int64_t> samples_;
  LatencyHistogram histogram_;
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  long double sum_ns_ = 0.0L;  // long double: hours of samples of ~1e4..1e7 ns stay far inside its 64-bit mantissa
};

/// CSV "lower_us,upper_us,count" of the non-empty bins; the overflow bin is the row "<limit>,inf,<count>".
bool writeHistogramCsv(const LatencyHistogram& h, const std::string& path, std::string& error);

struct AsciiHistogramOptions {
  /// Bucket edges in us, ascending, first 0; the last bucket is ">= last edge". Log-scaled 1-2-5 by default so
  /// that the tail (what jitter is about) gets as many lines as the body.
  std::vector<std::int64_t> edges_us = {0, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};
  int bar_width = 40;  ///< characters of the longest bar; bar lengths scale with log10(1 + count)
  std::string title;   ///< printed first when not empty
};

/// Terminal histogram of the histogram's counts in the option's buckets, one line per bucket:
/// "  100-200 us   |#######                | 12 (0.040%)". Buckets beyond the histogram limit collect its overflow.
std::string asciiHistogram(const LatencyHistogram& h, const AsciiHistogramOptions& options = {});

}  // namespace agi::rt
