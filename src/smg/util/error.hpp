#pragma once
// The project's error types. smg::Error is bad input: it carries a key path in the
// scenario's own naming (e.g. "renewables.transition[1]") so that a file reader can add
// the file name and line. smg::SettingsError is a job setting out of range; its key is the
// settings field ("iterations"), which the CLI says as its flag (--iterations) and Python as
// its keyword (iterations=). smg::InternalError is a bug: a failed SMG_CHECK, which names the
// expression and the values it compared.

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

/// A setting of a job (app/) that is not allowed; key() is the settings field name.
class SettingsError : public Error {
 public:
  SettingsError(std::string field, std::string message) : Error(std::move(field), std::move(message)) {}
};

/// A broken internal invariant: a bug in smg, not a problem of the input.
class InternalError : public Error {
 public:
  explicit InternalError(std::string message) : Error(std::move(message)) {}
};

}  // namespace smg

/// Internal invariant: a bug if it fails, not a user error. Throws smg::InternalError naming
/// the expression and the place, followed by the message.
#define SMG_CHECK(cond, ...)                                                                                         \
  do {                                                                                                               \
    if (!(cond))                                                                                                     \
      throw ::smg::InternalError(::fmt::format("internal error at {}:{}: check `{}` failed: {}", __FILE__, __LINE__, \
                                               #cond, ::fmt::format(__VA_ARGS__)));                                  \
  } while (0)

/// Comparisons that print both values when they fail (as OpenSpiel's SPIEL_CHECK_EQ):
/// SMG_CHECK_EQ(a, b) says "check `a == b` failed: 3 vs 4".
#define SMG_CHECK_OP(a, op, b)                                                                                         \
  do {                                                                                                                 \
    const auto& smg_check_a_ = (a);                                                                                    \
    const auto& smg_check_b_ = (b);                                                                                    \
    if (!(smg_check_a_ op smg_check_b_))                                                                               \
      throw ::smg::InternalError(::fmt::format("internal error at {}:{}: check `{} {} {}` failed: {} vs {}", __FILE__, \
                                               __LINE__, #a, #op, #b, smg_check_a_, smg_check_b_));                    \
  } while (0)
#define SMG_CHECK_EQ(a, b) SMG_CHECK_OP(a, ==, b)
#define SMG_CHECK_NE(a, b) SMG_CHECK_OP(a, !=, b)
#define SMG_CHECK_LT(a, b) SMG_CHECK_OP(a, <, b)
#define SMG_CHECK_LE(a, b) SMG_CHECK_OP(a, <=, b)
#define SMG_CHECK_GE(a, b) SMG_CHECK_OP(a, >=, b)
#define SMG_CHECK_GT(a, b) SMG_CHECK_OP(a, >, b)
