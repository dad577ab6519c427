// Fuzzes `etdmpc view`'s reader (bench/replay_view.hpp): the input is written to a scratch file,
// read with bench::read_run_record, turned into the replay's data with bench::replay_data and
// into a page with bench::replay_page, as the command does. Anything that is not a run record it
// can show must end in etdmpc::InputError naming the file and the field (caught here); any other
// exception (the JSON library's type_error or out_of_range among them), a crash, a hang, a leak
// or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/replay_view.hpp"
#include "common/input_error.hpp"
#include "fuzz/scratch_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  etdmpc::fuzz::init_scratch_file("view", ".json");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace etdmpc;
  const std::string scratch = fuzz::write_scratch_file(data, size);
  try {
    const nlohmann::json record = bench::read_run_record(scratch);
    bench::replay_page("<script>/*ETDMPC_VIEW_DATA*/</script>",
                       bench::replay_data(record, scratch));
  } catch (const InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
