#pragma once
// Exceptions for misuse. Planning outcomes are statuses, never exceptions; these are for bad input.

#include <stdexcept>
#include <string>

namespace cmaplan {

/// A file the caller named does not exist or cannot be read (maps to Python's FileNotFoundError).
class FileNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws std::invalid_argument with `what` when `ok` is false.
inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace cmaplan
