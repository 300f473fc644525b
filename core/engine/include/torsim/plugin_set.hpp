// The plugin objects of one run: one per kind (torsim/plugin_kinds.hpp), each
// with the name messages call it by ("torsion plugin 'paper'").
#pragma once

#include <array>
#include <memory>
#include <string>

#include "torsim/error.hpp"
#include "torsim/export.hpp"
#include "torsim/plugin_kinds.hpp"
#include "torsim/plugin_object.hpp"

namespace torsim {

class PluginSet {
 public:
  /// Sets the object of its kind, called `name` in messages.
  void set(std::shared_ptr<PluginObject> object, const std::string& name) {
    if (!object) throw Error("no " + std::string("plugin object for '") + name + "'");
    const int k = index_of(object->kind());
    objects_[static_cast<std::size_t>(k)] = std::move(object);
    labels_[static_cast<std::size_t>(k)] =
        std::string(kPluginKinds[k].name) + " plugin '" + name + "'";
  }
  /// The object of kind k (empty until set).
  const std::shared_ptr<PluginObject>& operator[](PluginKind k) const {
    return objects_[static_cast<std::size_t>(index_of(k))];
  }
  /// The object of T's kind (T::kKind) as T: set() checked its kind.
  template <class T>
  std::shared_ptr<T> get() const {
    return std::static_pointer_cast<T>((*this)[T::kKind]);
  }
  /// "torsion plugin 'paper'": what messages about the object of kind k say.
  const std::string& label(PluginKind k) const {
    return labels_[static_cast<std::size_t>(index_of(k))];
  }

 private:
  std::array<std::shared_ptr<PluginObject>, kPluginKindCount> objects_;
  std::array<std::string, kPluginKindCount> labels_;
};

}  // namespace torsim
