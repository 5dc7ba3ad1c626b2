// rt_mesh/result.h — error values for everything a user's input can break.
//
// The library never prints and never exits: a function that can fail on user
// input returns Result<T> (a value or an Error) or Status (just an Error or
// nothing). Assertions are kept for programmer errors only.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace rtm {

/// One-line, human-readable reason, naming the first bad element
/// ("triangle 17: zero area", "points[3]: not finite").
struct Error {
  std::string message;
};

/// Either a T or an Error. Deliberately small: ok(), value(), error().
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}             // NOLINT: implicit on purpose
  Result(Error error) : v_(std::move(error)) {}         // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

/// Success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : e_(std::move(error)) {}  // NOLINT
  bool ok() const { return !e_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *e_; }

 private:
  std::optional<Error> e_;
};

inline Error make_error(std::string message) { return Error{std::move(message)}; }

}  // namespace rtm
