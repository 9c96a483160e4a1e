#include "cmd/common/output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"

namespace svr::cli {

namespace {

// Writes all of `bytes` to `fd`; returns errno on failure, 0 on success.
int write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return 0;
}

// Creates the hidden temporary file beside `path` (".NAME.XXXXXX") and returns its
// descriptor, its name in `temporary`; throws InputError when the folder cannot take it.
int create_temporary(const std::string& path, std::string& temporary) {
  const std::filesystem::path target(path);
  std::string hidden = target.filename().string();
  hidden.insert(hidden.begin(), '.');
  hidden += ".XXXXXX";
  temporary = (target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path()) / hidden;
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) throw InputError(std::string("cannot create output: ") + std::strerror(errno), path);
  return fd;
}

}  // namespace

std::string read_input(const std::string& path) {
  if (path == "-") {
    std::ostringstream all;
    all << std::cin.rdbuf();
    if (std::cin.bad()) throw InputError("cannot read standard input", "stdin");
    return all.str();
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError("is a directory, expected a file", path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(std::string("cannot open: ") + std::strerror(errno), path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void refuse_binary_terminal(const std::string& path) {
  if (path == "-" && ::isatty(STDOUT_FILENO))
    throw UsageError("refusing to write binary output to a terminal; redirect it or give -o FILE");
}

void check_writable(const std::string& path) {
  if (path.empty() || path == "-") return;
  std::string temporary;
  ::close(create_temporary(path, temporary));
  std::remove(temporary.c_str());
}

void write_output(const std::string& path, std::string_view bytes, bool binary) {
  if (binary) refuse_binary_terminal(path);
  if (path == "-") {
    std::cout.flush();
    if (const int error = write_all(STDOUT_FILENO, bytes)) {
      if (error == EPIPE) throw ClosedPipe{};
      throw InputError(std::string("cannot write: ") + std::strerror(error), "stdout");
    }
    return;
  }
  std::string temporary;
  const int fd = create_temporary(path, temporary);
  ::fchmod(fd, 0644);  // mkstemp makes 0600; an output file is as readable as any other
  const int error = write_all(fd, bytes);
  const int close_error = ::close(fd) ? errno : 0;
  if (error || close_error || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int reported = error ? error : close_error ? close_error : errno;
    std::remove(temporary.c_str());
    throw InputError(std::string("cannot write output: ") + std::strerror(reported), path);
  }
}

}  // namespace svr::cli
