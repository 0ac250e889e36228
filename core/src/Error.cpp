#include "pipescan/core/Error.hpp"

#include <cstdio>
#include <cstdlib>

namespace pipescan::core {
namespace {

std::string formatWhat(const std::string& reason, const std::string& file, int line) {
  if (file.empty()) return reason;
  if (line > 0) return str(file, ":", line, ": ", reason);
  return str(file, ": ", reason);
}

}  // namespace

InputError::InputError(const std::string& reason, const std::string& file, int line)
    : std::runtime_error(formatWhat(reason, file, line)),
      file_(file),
      line_(line),
      reason_(reason) {}

namespace detail {

void checkFailed(const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "pipescan: internal error at %s:%d: %s\n", file, line, message.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace detail
}  // namespace pipescan::core
