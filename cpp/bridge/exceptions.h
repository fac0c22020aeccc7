// Included first by every bridge header: cxx calls this for every C++ function declared to return
// Result, so every exception, not only std::exception, becomes a Rust Err instead of terminating
// the process.
#pragma once

#include <exception>

namespace rust {
namespace behavior {
template <typename Try, typename Fail>
static void trycatch(Try&& func, Fail&& fail) noexcept try {
  func();
} catch (const std::exception& e) {
  fail(e.what());
} catch (...) {
  fail("unknown C++ exception (not derived from std::exception)");
}
}  // namespace behavior
}  // namespace rust
