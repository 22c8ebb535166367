// libFuzzer target: mdfbake eval's CSV reader (cli/eval_input.h). The input is fed in two
// chunks split where its first byte says, so that chunk boundaries are fuzzed too.
// Invariants: every point has 4 or 9 finite numbers, errors stay bounded.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "eval_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  for (bool brdf : {false, true}) {
    size_t points = 0;
    cli::EvalReader reader("fuzz", brdf, [&](const cli::EvalPoint& p) {
      if (p.count != 4 && !(p.count == 9)) std::abort();
      if (brdf && p.count != 9) std::abort();
      for (int k = 0; k < p.count; ++k)
        if (!std::isfinite(p.v[k])) std::abort();
      ++points;
    });
    const size_t split = size ? data[0] % (size + 1) : 0;
    if (reader.feed(text, split)) reader.feed(text + split, size - split);
    reader.finish();
    if (reader.errors().size() > cli::EvalReader::kKeptErrors) std::abort();
    for (const auto& e : reader.errors())
      if (e.size() > 2 * cli::EvalReader::kEchoChars + 200) std::abort();
    if (reader.errorCount() + points > size + 1) std::abort();  // at most one a line
  }
  return 0;
}
