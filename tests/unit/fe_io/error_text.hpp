#pragma once
// Helpers of the fe_io tests, which assert on the text of the error messages (STYLE.md §4).
#include <functional>
#include <string>

#include "underride/common/error.hpp"

namespace underride::test {

/// The message of the InputError `f` throws, or "(no error)".
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
inline bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace underride::test
