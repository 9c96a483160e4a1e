// Input and output files for the tools: "-" is stdin / stdout. Output goes to a temporary
// file beside the target and is renamed over it on commit(), so a failed run leaves no
// partial file; binary output to a terminal is refused.
#pragma once

#include <string>
#include <string_view>

namespace svr::cli {

// The whole input; throws InputError when it cannot be read.
std::string read_input(const std::string& path);

// Thrown when the reader of stdout has gone away (EPIPE): the tool stops quietly.
struct ClosedPipe {};

// Throws UsageError when binary output would go to a terminal; tools whose work is long
// call it before starting.
void refuse_binary_terminal(const std::string& path);

// Throws InputError, as write_output would, when a file cannot be made beside `path` (its
// folder is missing or not writable); "-" and "" pass. Tools whose work is long call it
// for every file they will write before starting.
void check_writable(const std::string& path);

// Writes `bytes` to `path` ("-" = stdout) atomically. `binary` refuses a terminal.
void write_output(const std::string& path, std::string_view bytes, bool binary);

}  // namespace svr::cli
