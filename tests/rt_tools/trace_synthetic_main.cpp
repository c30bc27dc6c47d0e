// trace_synthetic_writer FILE [TICKS]: writes the synthetic flight trace of trace_synthetic.hpp (for the
// command-line tests of `agi trace` and for trying the export on a race-sized trace without flying).
#include <cstdio>
#include <string>

#include "tests/rt_tools/trace_synthetic.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: trace_synthetic_writer FILE [TICKS]\n");
    return 2;
  }
  agi::trace::test::SyntheticFlight f;
  if (argc == 3) f.ticks = std::stoi(argv[2]);
  std::string error;
  if (!agi::trace::test::writeSyntheticTrace(argv[1], f, {{"config", "synthetic"}, {"period_ns", "2000000"}},
                                             error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::printf("%s: %d ticks\n", argv[1], f.ticks);
  return 0;
}
