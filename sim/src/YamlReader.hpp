#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <string>

#include "pipescan/core/Error.hpp"

namespace pipescan::sim {

// yaml-cpp's own exceptions (a bad conversion, a key that is a mapping) as InputError with the
// file and line: whatever a parser did not check itself still ends as file:line: reason.
template <typename F>
auto translateYamlErrors(const std::string& file, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const YAML::Exception& e) {
    throw core::InputError(core::str("YAML: ", e.msg), file,
                           e.mark.is_null() ? 0 : e.mark.line + 1);
  }
}

// Reads typed values out of YAML nodes; every error carries the file and the node's line.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& reason) const {
    throw core::InputError(reason, file_, at.IsDefined() ? at.Mark().line + 1 : 0);
  }

  void allowKeys(const YAML::Node& map, std::initializer_list<const char*> keys,
                 const char* what) const {
    if (!map.IsMap()) fail(map, core::str(what, " must be a mapping"));
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, core::str("a key of ", what, " must be a word"));
      const auto key = kv.first.as<std::string>();
      bool ok = false;
      for (const char* k : keys) ok = ok || key == k;
      if (!ok) {
        std::string list;
        for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
        throw core::InputError(
            core::str("unknown key '", key, "' in ", what, " (known: ", list, ")"), file_,
            kv.first.Mark().line + 1);
      }
    }
  }

  double number(const YAML::Node& n, const char* what) const {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, core::str(what, " must be a number"));
    }
    if (!std::isfinite(v)) fail(n, core::str(what, " is not a finite number"));
    return v;
  }

  double positive(const YAML::Node& n, const char* what) const {
    const double v = number(n, what);
    if (!(v > 0.0)) fail(n, core::str(what, " must be positive (got ", v, ")"));
    return v;
  }

  std::string text(const YAML::Node& n, const char* what) const {
    if (!n.IsScalar()) fail(n, core::str(what, " must be a string"));
    return n.as<std::string>();
  }

  Eigen::VectorXd vector(const YAML::Node& n, int size, const char* what) const {
    if (!n.IsSequence() || static_cast<int>(n.size()) != size)
      fail(n, core::str(what, " must be a list of ", size, " numbers"));
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = number(n[i], what);
    return v;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace pipescan::sim
