// Fuzzes `etdmpc export`'s readers (bench/csv_export.hpp): the input is written to a scratch file
// and exported with bench::export_csv (a run record, a comparison or a cells file, by its schema),
// then turned into CSV text as the command writes it. Valid JSON of the wrong shape (a number
// where an object is, a field missing) must end in etdmpc::InputError naming the JSON path
// (caught here); any other exception (the JSON library's type_error or out_of_range among them), a
// crash, a hang, a leak or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/csv_export.hpp"
#include "common/input_error.hpp"
#include "fuzz/scratch_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  etdmpc::fuzz::init_scratch_file("export", ".json");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace etdmpc;
  const std::string scratch = fuzz::write_scratch_file(data, size);
  try {
    const bench::CsvExport table = bench::export_csv(scratch);
    bench::csv_text(table.rows);
  } catch (const InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
