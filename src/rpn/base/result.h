#pragma once
// Expected outcomes as values: Result<T> for parsing and I/O, Error with a one-line message.
// Broken invariants are exceptions (see check.h); the process edge maps both to exit codes.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace rpn {

// What went wrong, as one line a user can act on ("goal: position 5: expected '('").
struct Error {
  std::string message;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}          // NOLINT: implicit by design
  Result(Error error) : data_(std::move(error)) {}      // NOLINT: implicit by design

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // Precondition: ok().
  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // Precondition: !ok().
  const Error& error() const { return std::get<1>(data_); }

 private:
  std::variant<T, Error> data_;
};

// Result<void>: success or an Error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

using Status = Result<void>;

inline Status ok_status() { return Status(); }

}  // namespace rpn

// Propagates an error from an expression returning Result<...>/Status.
#define RPN_RETURN_IF_ERROR(expr)               \
  do {                                          \
    auto rpn_status_ = (expr);                  \
    if (!rpn_status_.ok()) return rpn_status_.error(); \
  } while (0)
