#pragma once
// The one project error type. Input errors carry a key path in the scenario's own
// naming (e.g. "renewables.transition[1]") so that a file reader can add the file
// name and line; internal invariants use SMG_CHECK, which names the expression.

#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace smg {

class Error : public std::runtime_error {
 public:
  explicit Error(std::string message) : std::runtime_error(message), detail_(std::move(message)) {}
  /// `key`: where in the input the problem is ("" if not tied to a key).
  Error(std::string key, std::string message)
      : std::runtime_error(key.empty() ? message : key + ": " + message),
        key_(std::move(key)),
        detail_(std::move(message)) {}

  const std::string& key() const { return key_; }
  /// The message without the key prefix.
  const std::string& detail() const { return detail_; }

 private:
  std::string key_;
  std::string detail_;
};

}  // namespace smg

/// Internal invariant: a bug if it fails, not a user error.
#define SMG_CHECK(cond, ...)                                                                                        \
  do {                                                                                                              \
    if (!(cond))                                                                                                    \
      throw ::smg::Error(::fmt::format("internal error at {}:{}: check `{}` failed: {}", __FILE__, __LINE__, #cond, \
                                       ::fmt::format(__VA_ARGS__)));                                                \
  } while (0)
