// Fuzzes the reading of a cells file (JSON Lines, bench/cell_store.hpp): the input is written to
// a scratch file and read back with bench::CellStore::read (without repair) and with
// bench::merge_cell_files, as a rerun of a sweep and `etdmpc merge` read it. Bad input must end in
// etdmpc::InputError (caught here); any other exception, a crash, a hang, a leak or a sanitizer
// report is a finding (a cells file may be torn, hand-edited or another study's).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "bench/cell_store.hpp"
#include "common/input_error.hpp"

namespace fs = std::filesystem;

namespace {

/// The digest the seed corpus's lines carry (fuzz/corpus/cell_store/).
constexpr const char* kDigest = "0123456789abcdef";
constexpr const char* kSchema = "etdmpc.sweep/1";
fs::path scratch;  // $TMPDIR/etdmpc-fuzz-cells-<pid>.jsonl

void remove_scratch() {
  std::error_code ignored;
  fs::remove(scratch, ignored);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scratch =
      fs::temp_directory_path() / ("etdmpc-fuzz-cells-" + std::to_string(::getpid()) + ".jsonl");
  std::atexit(remove_scratch);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace etdmpc;
  {
    std::ofstream out(scratch, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) std::abort();  // the scratch folder is gone or full: not a finding in the readers
  }
  try {
    bench::CellStore(scratch.string(), kSchema, kDigest).read(false);
  } catch (const InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  try {
    // Written out again as `etdmpc merge` does (apps/sweep_command.cpp): dump() recurses.
    std::string text;
    for (const auto& line : bench::merge_cell_files({scratch.string()}, kSchema)) {
      text += line.dump() + "\n";
    }
  } catch (const InputError& e) {
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
