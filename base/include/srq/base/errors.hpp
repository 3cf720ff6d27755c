#pragma once
// The one exception hierarchy of srq. Library code throws these with a message naming
// the input (file, line, key or element id). Services catch srq::Error at the boundary.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace srq {

/// Base of every error srq throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input data: a file, message or value that does not meet its documented format.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be parsed at all (not YAML/XML/JSON/PCD, truncated, wrong record size).
class ParseError : public InputError {
 public:
  using InputError::InputError;
};

/// A well-formed input whose content is invalid (missing ids, dangling successors, NaN, width <=
/// 0).
class ValidationError : public InputError {
 public:
  using InputError::InputError;
};

/// Bad configuration: unknown key, wrong type, value out of range. Names the key path.
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

/// A route that cannot be built: unknown lane id, or a lane that is not a successor of the one
/// before.
class RouteError : public Error {
 public:
  using Error::Error;
};

/// A function called with arguments outside its documented domain (programmer error made visible).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// Failure of an I/O or middleware operation (cannot open a file, DDS entity creation failed).
class IoError : public Error {
 public:
  using Error::Error;
};

/// What an Options struct's Validate() found out of its documented range: the field apart from
/// the message, so a config reader names the YAML key without parsing prose. A nested options
/// struct's field carries its member name ("memory.max_gap_s"); a rule over several fields names
/// the first one a user should look at.
struct FieldError {
  std::string field;    ///< the member (= YAML key under the options' section)
  std::string message;  ///< what is wrong, e.g. "must be > 0"
  /// "field message", the text IsValid() reports.
  std::string text() const { return field + " " + message; }
};

/// Ceres-style IsValid() from a Validate() result: true if there is no error, else false with
/// *why (if given) = error->text().
inline bool reportValidity(const std::optional<FieldError>& error, std::string* why) {
  if (error && why != nullptr) {
    *why = error->text();
  }
  return !error;
}

/// Base of an Options struct that declares `std::optional<FieldError> Validate() const`: gives it
/// the Ceres-style IsValid() (CRTP). Options built from brace lists (positional or designated)
/// define IsValid() themselves with reportValidity(), since a base would be the list's first
/// element.
template <typename Options>
struct Validatable {
  /// Ceres-style: false and *why = "field message" if Validate() finds an error.
  bool IsValid(std::string* why) const {
    return reportValidity(static_cast<const Options&>(*this).Validate(), why);
  }
};

/// A nested options struct's error with "prefix." before its field.
inline std::optional<FieldError> nestedError(std::string_view prefix,
                                             std::optional<FieldError> error) {
  if (error) {
    error->field = std::string(prefix) + "." + error->field;
  }
  return error;
}

}  // namespace srq
