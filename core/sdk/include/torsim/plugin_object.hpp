// The common base of every object a plugin creates.
#pragma once

#include "torsim/export.hpp"

namespace torsim {

class TORSIM_API PluginObject {
 public:
  PluginObject() = default;
  PluginObject(const PluginObject&) = delete;
  PluginObject& operator=(const PluginObject&) = delete;
  virtual ~PluginObject();
};

}  // namespace torsim
