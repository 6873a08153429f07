#pragma once
// The two kinds of failure an Agglo user can meet, and the exit codes they map to (docs/apps.md,
// "Every app").
#include <stdexcept>
#include <string>

namespace agglo {

// Bad input: a configuration key, a file, a line. Apps exit with code 2.
// The message must name the key or file (and line) and what is allowed.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure while running (a blow-up, a full disk). Apps exit with code 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace agglo
