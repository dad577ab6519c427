// Fuzzes the solver spec reader: bytes -> parse_json_text -> solvers::make_solver. The solver is
// only constructed, never run (a solve can take seconds). Bad input must end in
// etdmpc::InputError (caught here); any other exception, a crash, a hang, a leak or a sanitizer
// report is a finding (a scenario's and a study's "solver" come from user files).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "solvers/registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json document = etdmpc::parse_json_text(text, "fuzz");
    etdmpc::solvers::make_solver(document);
  } catch (const etdmpc::InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
