// Errors as values: every fallible library call returns Expected<T>, holding either
// the value or an Error whose message a user can act on. The library never throws
// across its public API and never prints.
#pragma once

#include <utility>
#include <variant>

#include "triax/core/error.hpp"

namespace triax {

template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Expected(Error error) : state_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<T>(state_); }
  const T& value() const& { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

// For calls that return nothing on success.
struct Ok {};
using Status = Expected<Ok>;

}  // namespace triax
