#include "pipescan/core/Error.hpp"

#include <cstdio>
#include <cstdlib>

namespace pipescan::core {
namespace {

std::string formatWhat(const std::string& reason, const std::string& file, int line) {
  if (file.empty()) return printable(reason);
  if (line > 0) return str(printable(file), ":", line, ": ", printable(reason));
  return str(printable(file), ": ", printable(reason));
}

}  // namespace

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
    } else {
      char escaped[5];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    }
  }
  return out;
}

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
