// Fuzzes the reading of a cells file (JSON Lines, bench/cell_store.hpp): the input is written to
// a scratch file and read back with bench::CellStore::read (without repair, as a sweep's rerun
// reads it: 100 cells, the sweep's line shape) and with bench::merge_sweep_files, whose lines are
// then summarised and printed as `etdmpc merge` does (so a line the shape check lets through but
// the summary cannot read is a finding). Bad input must end in
// etdmpc::InputError (caught here); any other exception, a crash, a hang, a leak or a sanitizer
// report is a finding (a cells file may be torn, hand-edited or another study's).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/cell_store.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_summary.hpp"
#include "common/input_error.hpp"
#include "fuzz/scratch_file.hpp"

namespace {

/// The digest the seed corpus's lines carry (fuzz/corpus/cell_store/).
constexpr const char* kDigest = "0123456789abcdef";
constexpr const char* kSchema = "etdmpc.sweep/1";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  etdmpc::fuzz::init_scratch_file("cells", ".jsonl");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace etdmpc;
  const std::string scratch = fuzz::write_scratch_file(data, size);
  try {
    bench::CellStore(scratch, kSchema, kDigest, 100, bench::sweep_line_shape())
        .read(false);
  } catch (const InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  try {
    // Summarised and written out again as `etdmpc merge` does (apps/sweep_command.cpp): dump()
    // recurses, and the summary reads the lines' fields.
    const auto lines = bench::merge_sweep_files({scratch});
    std::string text;
    for (const auto& line : lines) text += line.dump() + "\n";
    text += bench::format_sweep_summary(bench::sweep_summary_from_lines(lines));
  } catch (const InputError& e) {
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
