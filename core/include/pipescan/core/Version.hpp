#pragma once

namespace pipescan::core {

/// The project version, "MAJOR.MINOR.PATCH", as set in the top-level CMakeLists.txt.
const char* version();

}  // namespace pipescan::core
