// Small text helpers for messages.
#pragma once

#include <string>
#include <vector>

namespace svr {

// "a, b, c"; with a quote, "'a', 'b', 'c'".
std::string join(const std::vector<std::string>& names, const std::string& separator = ", ",
                 const std::string& quote = "");
// The shortest "%g" form of a number, as messages quote it.
std::string shortest(double value);
// `text` as one printable line, as error messages are written: valid UTF-8 kept, control
// bytes and invalid UTF-8 written as \xNN.
std::string printable_line(const std::string& text);

}  // namespace svr
