#pragma once
/// \file Error kinds shared by every module.
///
/// Bad input (a scene file, a mesh, a parameter, an option) raises InputError with a message
/// that names the problem; the CLI turns it into one line on stderr and exit code 2.
/// Programmer errors are asserts.
#include <stdexcept>
#include <string>

namespace breaksim {

/// Bad user input: the message names the key, file or value at fault.
class InputError : public std::runtime_error {
public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// The environment failed (missing tool or driver, failed write or rename): exit code 3.
class EnvironmentError : public std::runtime_error {
public:
  explicit EnvironmentError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace breaksim
