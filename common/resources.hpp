#pragma once
// Where the shipped data (data/: scenarios, study specs, the FHOCP library, the paper's tables)
// and the figure tools (tools/) are, wherever the program or the Python module runs from:
//  1. the folder named by the environment variable ETDMPC_DATA_DIR, if set;
//  2. a folder set by set_resource_root() (the Python package sets its installed share/etdmpc);
//  3. <the executable's folder>/../share/etdmpc, the layout `cmake --install` writes;
//  4. the source tree the libraries were built from (a build tree, or a checkout).
// The first that holds data/ wins.
#include <filesystem>
#include <string>

namespace etdmpc {

/// The folder holding data/ and tools/. Throws InputError (at "ETDMPC_DATA_DIR") when none of the
/// places above holds data/, naming them.
std::filesystem::path resource_root();

/// resource_root() / relative, e.g. "data/reference/paper-tables.json".
std::string resource_path(const std::string& relative);

/// Overrides place 2 (the Python package calls it at import); "" clears it.
void set_resource_root(const std::string& folder);

/// `file` as given when it exists (relative to the working directory or absolute); otherwise, for
/// a bare name such as "paper-example-1" or "paper-example-1.json", the shipped file of that name
/// in resource_root()/`shipped_folder` (e.g. "data/scenarios") when there is one; otherwise
/// `file` unchanged (so the reader reports it missing).
std::string find_input_file(const std::string& file, const std::string& shipped_folder);

}  // namespace etdmpc
