// ictinus/core/result.hpp: the error-carrying return type of every fallible SDK call.
//
// Preprocessing and IO never throw across the public API and never abort on bad
// input: they return Result<T>, which holds either a value or an Error whose
// message names the input and the problem ("bunny.ply: line 12: vertex 7 has a NaN
// coordinate"). Result<void> is the value-less form.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace ictinus {

struct Error {
  std::string message;  // one line: "<input>: <problem>"
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}
  Result(Error error) : state_(std::move(error)) {}

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // Precondition: ok().
  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // Precondition: !ok().
  const Error& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, Error> state_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {}

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

// Builds an Error from "<subject>: <problem>", the one message shape of the SDK.
inline Error make_error(std::string_view subject, std::string_view problem) {
  std::string message;
  message.reserve(subject.size() + problem.size() + 2);
  message.append(subject).append(": ").append(problem);
  return Error{std::move(message)};
}

}  // namespace ictinus
