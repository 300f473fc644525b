// The common base of every object a plugin creates.
#pragma once

#include "torsim/export.hpp"
#include "torsim/plugin_kinds.hpp"

namespace torsim {

class TORSIM_API PluginObject {
 public:
  PluginObject() = default;
  PluginObject(const PluginObject&) = delete;
  PluginObject& operator=(const PluginObject&) = delete;
  virtual ~PluginObject();
  /// The kind of plugin the object is: its interface says so (each interface
  /// implements do_kind() as `final`, returning its kKind), so the registry
  /// checks what a library created without knowing the interface's type.
  PluginKind kind() const { return do_kind(); }

 private:
  virtual PluginKind do_kind() const = 0;
};

}  // namespace torsim
