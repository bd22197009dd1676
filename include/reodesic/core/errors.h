#pragma once
// The library's few error types. The command line turns each into one clear line and an exit code
// (see exit_code()); nothing in the library prints or exits by itself.
#include <stdexcept>
#include <string>

namespace reodesic {

// Base of every error this library throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  virtual int exit_code() const { return 1; }
};

// A file could not be opened, read or written.
class IOError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 2; }
};

// The input was read but is not something the operation can serve (malformed file contents, index out
// of range, NaN coordinates, fewer vertices than samples, zero area, mismatched map and truth, ...).
class InvalidInputError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 3; }
};

// A numerical solver failed (eigen-solver did not converge, factorisation failed).
class SolverError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 4; }
};

}  // namespace reodesic
