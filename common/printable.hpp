#pragma once
// Text from input files and arguments goes into error messages; control characters in it (a
// newline, an escape sequence, a NUL) would break the one-line message or drive the terminal.
// Messages are printed through printable(), which spells them out instead.
#include <string>
#include <string_view>

namespace etdmpc {

/// `text` with every control character (bytes 0-31 and 127) written as \n, \r, \t or \xHH, so
/// that it prints as one line and means the same on any terminal. Other bytes (UTF-8 included)
/// are kept.
std::string printable(std::string_view text);

}  // namespace etdmpc
