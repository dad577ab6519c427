// Fuzzes the study spec readers, which read a file: the first byte picks the reader (% 4: sweep,
// suite, scale, compare), the rest is written to <sandbox>/studies/spec.json and read with
// bench::read_sweep_spec, read_suite_spec, read_scale_spec or compare_spec_from_json. Only the
// spec is read (the readers generate and check scenarios, nothing is flown or solved). Paths in
// a spec resolve against its folder (bench/study_spec.hpp resolve_path), so the sandbox, a fresh
// folder per process, holds copies of a few shipped files in the layout data/ has (studies/,
// scenarios/, fhocp/), and an input naming any path that resolves outside it is skipped: the
// fuzzer must not read real files (/dev/zero, a large tree for a glob). Bad input must end in
// etdmpc::InputError (caught here); any other exception, a crash, a hang, a leak or a sanitizer
// report is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "bench/compare.hpp"
#include "bench/scale.hpp"
#include "bench/study_spec.hpp"
#include "bench/suite.hpp"
#include "bench/sweep.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace fs = std::filesystem;

namespace {

fs::path sandbox;  // $TMPDIR/etdmpc-fuzz-study-<pid>

void remove_sandbox() {
  std::error_code ignored;
  fs::remove_all(sandbox, ignored);
}

/// Whether every string in the document, taken as a path the way the readers resolve it,
/// stays inside the sandbox.
bool paths_stay_inside(const nlohmann::json& value, const fs::path& base) {
  if (value.is_string()) {
    const std::string p = etdmpc::bench::resolve_path(base, value.get<std::string>());
    const std::string root = sandbox.string() + "/";
    return p.compare(0, root.size(), root) == 0;
  }
  if (value.is_structured()) {
    for (const auto& item : value) {
      if (!paths_stay_inside(item, base)) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  sandbox = fs::temp_directory_path() / ("etdmpc-fuzz-study-" + std::to_string(::getpid()));
  remove_sandbox();
  const fs::path data = fs::path(ETDMPC_SOURCE_DIR) / "data";
  fs::create_directories(sandbox / "studies");
  fs::create_directories(sandbox / "scenarios");
  fs::create_directories(sandbox / "fhocp");
  for (const char* s : {"paper-example-1.json", "paper-example-2.json", "paper-example-3.json"}) {
    fs::copy_file(data / "scenarios" / s, sandbox / "scenarios" / s);
  }
  for (const char* f :
       {"paper-example-1-distributed-a1-k000.json", "paper-example-2-event-a1-k021.json"}) {
    fs::copy_file(data / "fhocp" / f, sandbox / "fhocp" / f);
  }
  std::atexit(remove_sandbox);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace etdmpc;
  if (size == 0) return 0;
  const int reader = data[0] % 4;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const fs::path folder = sandbox / "studies";
  const std::string file = (folder / "spec.json").string();
  try {
    const nlohmann::json document = parse_json_text(text, file);
    if (!paths_stay_inside(document, folder)) return 0;
    {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out << text;
      if (!out) std::abort();  // the sandbox is gone or full: not a finding in the readers
    }
    switch (reader) {
      case 0:
        bench::read_sweep_spec(file);
        break;
      case 1:
        bench::read_suite_spec(file);
        break;
      case 2:
        bench::read_scale_spec(file);
        break;
      default:
        bench::compare_spec_from_json(document, file, folder);
        break;
    }
  } catch (const InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
