#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace pipescan::core {

/// A problem with what the user gave us (a file, an option, a value): the tools turn it into
/// one line on stderr and exit code 2. `what()` is "file:line: reason", "file: reason" or
/// "reason", whichever parts are known, with control bytes escaped (core::printable).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& reason, const std::string& file = {}, int line = 0);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string reason_;
};

/// `text` with every control byte (newline, tab, NUL, ...) written as \xNN, so that a message
/// quoting a user's bytes stays one line on a terminal. Bytes from 0x80 (UTF-8) are kept.
std::string printable(const std::string& text);

/// Formats anything streamable into a string: `throw InputError(str("radius ", r, " < 0"))`.
template <typename... Args>
std::string str(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}

namespace detail {
[[noreturn]] void checkFailed(const char* file, int line, const std::string& message);
}  // namespace detail

}  // namespace pipescan::core

// Programmer errors (broken invariants, not bad input): print the expression and its operands,
// then abort. They stay on in release builds because a wrong simulation is worse than none.
#define PIPESCAN_CHECK(cond)                                                                    \
  do {                                                                                          \
    if (!(cond)) ::pipescan::core::detail::checkFailed(__FILE__, __LINE__, "CHECK(" #cond ")"); \
  } while (false)

#define PIPESCAN_CHECK_OP(a, op, b)                                                              \
  do {                                                                                           \
    const auto& pipescan_check_a = (a);                                                          \
    const auto& pipescan_check_b = (b);                                                          \
    if (!(pipescan_check_a op pipescan_check_b))                                                 \
      ::pipescan::core::detail::checkFailed(                                                     \
          __FILE__, __LINE__,                                                                    \
          ::pipescan::core::str("CHECK(" #a " " #op " " #b ") with " #a " = ", pipescan_check_a, \
                                ", " #b " = ", pipescan_check_b));                               \
  } while (false)

#define PIPESCAN_CHECK_EQ(a, b) PIPESCAN_CHECK_OP(a, ==, b)
#define PIPESCAN_CHECK_LT(a, b) PIPESCAN_CHECK_OP(a, <, b)
#define PIPESCAN_CHECK_LE(a, b) PIPESCAN_CHECK_OP(a, <=, b)
#define PIPESCAN_CHECK_GT(a, b) PIPESCAN_CHECK_OP(a, >, b)
#define PIPESCAN_CHECK_GE(a, b) PIPESCAN_CHECK_OP(a, >=, b)
