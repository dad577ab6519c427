# libFuzzer targets, one per input reader (ETDMPC_BUILD_FUZZERS; clang only). The libraries are
# built with -fsanitize=fuzzer-no-link,address,undefined (the top-level CMakeLists.txt adds that
# through etdmpc_warnings); each target here adds libFuzzer's main. Run them with scripts/fuzz.
foreach(target scenario trigger solver fhocp study_spec cell_store export view)
  add_executable(${target}_fuzzer ${target}_fuzzer.cpp)
  target_link_libraries(${target}_fuzzer PRIVATE etdmpc::studies etdmpc_warnings)
  target_compile_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  # study_spec_fuzzer copies a few shipped files from data/ into its sandbox.
  target_compile_definitions(${target}_fuzzer PRIVATE ETDMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${target}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
