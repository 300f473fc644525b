// Finds plugin shared objects, checks their handshake and creates the
// objects they provide (Boost.DLL).
//
// Search path, in order: the plugin folder next to the core library
// (<libdir>/torsim/plugins, the same in the build tree and an install),
// every folder of TORSIM_PLUGIN_PATH (colon-separated), then the folders a
// config lists under `plugin_path`. Files named torsim-plugin-*.so are
// loaded; symlinks are resolved and each file is loaded once. A file that
// fails (no entry point, not a shared object, another SDK version, another
// ABI) is listed with the reason and never used. Two files providing the
// same kind and name are a conflict: creating that plugin is an error that
// names both files.
//
// Every object created keeps its library loaded for as long as it lives.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "torsim/error.hpp"
#include "torsim/export.hpp"
#include "torsim/params.hpp"
#include "torsim/plugin.hpp"

namespace torsim {

struct PluginInfo {
  std::string name;
  PluginKind kind = PluginKind::Normal;
  std::string version;
  std::string summary;
  std::string file;
  std::vector<ParamSpec> params;
  std::vector<std::string> conflicts;  ///< other files providing the same kind and name
};

struct PluginFailure {
  std::string file;
  std::string reason;
};

class TORSIM_API Registry final {
 public:
  /// Scans the default search path plus `extra_dirs`. Each library is first
  /// loaded in a child process (probe): one that crashes or hangs there is a
  /// failure, never loaded here; the others are loaded into this process.
  /// A library that passed the probe before, unchanged since (device, inode,
  /// size, modification time), is not probed again (the probe cache).
  explicit Registry(const std::vector<std::string>& extra_dirs = {});
  ~Registry();
  Registry(Registry&&) noexcept;
  Registry& operator=(Registry&&) noexcept;

  /// The folders searched, in order.
  const std::vector<std::string>& search_path() const { return search_path_; }
  const std::vector<PluginInfo>& plugins() const { return plugins_; }
  const std::vector<PluginFailure>& failures() const { return failures_; }

  /// The plugin of that kind and name; throws PluginError listing those that exist.
  const PluginInfo& find(PluginKind kind, const std::string& name) const;
  /// Names of the plugins of one kind, sorted.
  std::vector<std::string> names(PluginKind kind) const;

  /// Creates an instance; the returned pointer keeps the library loaded.
  std::shared_ptr<PluginObject> create(PluginKind kind, const std::string& name,
                                       const ParamSet& params) const;
  /// The same as the interface T of the kind (T::kKind == kind).
  template <class T>
  std::shared_ptr<T> create_as(PluginKind kind, const std::string& name,
                               const ParamSet& params) const {
    if (kind != T::kKind)
      throw PluginError(std::string("a ") + to_string(kind) + " plugin is not a " +
                        to_string(T::kKind) + " plugin");
    return std::static_pointer_cast<T>(create(kind, name, params));  // create() checked its kind
  }

  /// The default folder of in-tree plugins (next to the core library).
  static std::string default_plugin_dir();

 private:
  struct Empty {};
  explicit Registry(Empty) {}
  /// How long one library may take to load in the probe [s].
  static constexpr int kProbeSeconds = 10;
  void scan(const std::string& dir, std::vector<std::string>& files);
  /// Loads `files` in a child process; the ones that crash or hang it.
  static std::vector<PluginFailure> probe(const std::vector<std::string>& files);
  struct Library;
  /// The library at `file` (its canonical path), new; nullptr when that file
  /// was seen already (through a symlink or another folder).
  std::shared_ptr<Library> claim(const std::string& file);
  /// Loads a library and lists its plugins.
  void load(const std::string& file);
  void add(std::vector<PluginInfo> infos, const std::shared_ptr<Library>& library);
  std::vector<std::string> search_path_;
  std::vector<PluginInfo> plugins_;
  std::vector<PluginFailure> failures_;
  std::vector<std::shared_ptr<Library>> libraries_;  // parallel to plugins_
  std::vector<std::uint32_t> manifest_index_;        // parallel to plugins_: in its library
  std::vector<std::string> seen_;
};

}  // namespace torsim
