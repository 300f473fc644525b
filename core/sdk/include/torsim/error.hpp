// Exceptions thrown by torsim. Every error a user can cause is a torsim::Error
// with a message that says what is wrong and where.
#pragma once

#include <stdexcept>
#include <string>

#include "torsim/export.hpp"

namespace torsim {

class TORSIM_API Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~Error() override;
};

/// A configuration value is missing, unknown, mistyped or out of range.
class TORSIM_API ConfigError : public Error {
 public:
  using Error::Error;
  ~ConfigError() override;
};

/// A plugin could not be found, loaded, or failed while it ran.
class TORSIM_API PluginError : public Error {
 public:
  using Error::Error;
  ~PluginError() override;
};

/// Memory ran out (std::bad_alloc) while a plugin ran: the message names it.
class TORSIM_API OutOfMemoryError : public Error {
 public:
  using Error::Error;
  ~OutOfMemoryError() override;
};

}  // namespace torsim
