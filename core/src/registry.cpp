#include "torsim/registry.hpp"

#include <elf.h>

#include <algorithm>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace torsim {

namespace fs = std::filesystem;

namespace {

/// dlopen() of a truncated ELF file can crash the process (its segments are
/// mapped past the end of the file). Check the headers against the file size
/// first; returns an empty string when the file looks whole.
std::string check_elf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot open the file";
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  Elf64_Ehdr eh{};
  if (size < sizeof eh || !in.read(reinterpret_cast<char*>(&eh), sizeof eh))
    return "not a shared object: the file is too short for an ELF header";
  if (std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0) return "not a shared object: no ELF header";
  if (eh.e_ident[EI_CLASS] != ELFCLASS64) return "not a 64-bit ELF shared object";
  if (eh.e_type != ET_DYN) return "an ELF file, but not a shared object";
  const std::uint64_t sh_end = eh.e_shoff + std::uint64_t(eh.e_shnum) * eh.e_shentsize;
  if (sh_end > size)
    return "truncated: the section headers end past the file (" + std::to_string(size) + " bytes)";
  for (int i = 0; i < eh.e_phnum; ++i) {
    Elf64_Phdr ph{};
    in.seekg(static_cast<std::streamoff>(eh.e_phoff + std::uint64_t(i) * eh.e_phentsize));
    if (!in.read(reinterpret_cast<char*>(&ph), sizeof ph)) return "truncated program headers";
    if (ph.p_offset + ph.p_filesz > size)
      return "truncated: a segment ends past the end of the file (" + std::to_string(size) +
             " bytes)";
  }
  return {};
}

}  // namespace

struct Registry::Library {
  boost::dll::shared_library lib;
  const PluginManifest* manifest = nullptr;
};

Registry::~Registry() = default;
Registry::Registry(Registry&&) noexcept = default;
Registry& Registry::operator=(Registry&&) noexcept = default;

std::string Registry::default_plugin_dir() {
  const boost::dll::fs::path self = boost::dll::this_line_location();
  return (fs::path(self.string()).parent_path() / "torsim" / "plugins").string();
}

Registry::Registry(const std::vector<std::string>& extra_dirs) {
  search_path_.push_back(default_plugin_dir());
  if (const char* env = std::getenv("TORSIM_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string dir;
    while (std::getline(ss, dir, ':'))
      if (!dir.empty()) search_path_.push_back(dir);
  }
  for (const std::string& d : extra_dirs) search_path_.push_back(d);
  for (const std::string& d : search_path_) scan(d);
}

void Registry::scan(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string fname = e.path().filename().string();
    if (fname.rfind("torsim-plugin-", 0) == 0 && e.path().extension() == ".so")
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) load(f);
}

void Registry::load(const std::string& file) {
  std::error_code ec;
  const fs::path canon = fs::canonical(file, ec);
  const std::string path = ec ? file : canon.string();
  if (std::find(seen_.begin(), seen_.end(), path) != seen_.end()) return;
  seen_.push_back(path);

  if (const std::string bad = check_elf(path); !bad.empty()) {
    failures_.push_back({path, "cannot load the shared object: " + bad});
    return;
  }
  auto library = std::make_shared<Library>();
  try {
    library->lib.load(path, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    failures_.push_back({path, std::string("cannot load the shared object: ") + e.what()});
    return;
  }
  if (!library->lib.has("torsim_plugin_entry")) {
    failures_.push_back({path, "not a torsim plugin: no 'torsim_plugin_entry' entry point"});
    return;
  }
  const PluginHandshake* h = nullptr;
  try {
    h = library->lib.get_alias<const PluginHandshake*()>("torsim_plugin_entry")();
  } catch (const std::exception& e) {
    failures_.push_back({path, std::string("entry point failed: ") + e.what()});
    return;
  }
  if (h == nullptr || h->magic != kHandshakeMagic) {
    failures_.push_back({path, "entry point returned no valid torsim handshake"});
    return;
  }
  const std::string abi = h->abi_tag ? h->abi_tag : "(none)";
  if (h->api_version != kApiVersion || abi != TORSIM_ABI_TAG ||
      h->manifest_size != sizeof(PluginManifest)) {
    std::ostringstream m;
    m << "built against another torsim SDK: plugin has API version " << h->api_version << ", ABI '"
      << abi << "', manifest size " << h->manifest_size << "; this torsim has API version "
      << kApiVersion << ", ABI '" << TORSIM_ABI_TAG << "', manifest size " << sizeof(PluginManifest)
      << ". Rebuild the plugin against this SDK.";
    failures_.push_back({path, m.str()});
    return;
  }
  const PluginManifest* man = h->manifest;
  library->manifest = man;
  PluginInfo info;
  info.name = man->name;
  info.kind = man->kind;
  info.version = man->version;
  info.summary = man->summary;
  info.file = path;
  try {
    info.params = man->params();
  } catch (const std::exception& e) {
    failures_.push_back({path, std::string("parameter declaration threw: ") + e.what()});
    return;
  }
  for (PluginInfo& other : plugins_) {
    if (other.kind == info.kind && other.name == info.name) {
      other.conflicts.push_back(path);
      info.conflicts.push_back(other.file);
    }
  }
  plugins_.push_back(std::move(info));
  libraries_.push_back(std::move(library));
}

std::vector<std::string> Registry::names(PluginKind kind) const {
  std::vector<std::string> n;
  for (const PluginInfo& p : plugins_)
    if (p.kind == kind && std::find(n.begin(), n.end(), p.name) == n.end()) n.push_back(p.name);
  std::sort(n.begin(), n.end());
  return n;
}

const PluginInfo& Registry::find(PluginKind kind, const std::string& name) const {
  for (const PluginInfo& p : plugins_) {
    if (p.kind != kind || p.name != name) continue;
    if (!p.conflicts.empty()) {
      std::string m = std::string(to_string(kind)) + " plugin '" + name +
                      "' is provided by more than one file: " + p.file;
      for (const std::string& c : p.conflicts) m += " and " + c;
      throw PluginError(m);
    }
    return p;
  }
  std::string m = std::string("unknown ") + to_string(kind) + " plugin '" + name + "'; available: ";
  const std::vector<std::string> avail = names(kind);
  if (avail.empty()) m += "(none)";
  for (std::size_t i = 0; i < avail.size(); ++i) m += (i ? ", " : "") + avail[i];
  m += " (searched:";
  for (const std::string& d : search_path_) m += " " + d;
  m += ")";
  throw PluginError(m);
}

std::shared_ptr<PluginObject> Registry::create(PluginKind kind, const std::string& name,
                                               const ParamSet& params) const {
  const PluginInfo& info = find(kind, name);
  const std::size_t idx = static_cast<std::size_t>(&info - plugins_.data());
  std::shared_ptr<Library> lib = libraries_[idx];
  PluginObject* raw = nullptr;
  try {
    raw = lib->manifest->create(params);
  } catch (const std::exception& e) {
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' (" + info.file +
                      ") failed to construct: " + e.what());
  } catch (...) {
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' (" + info.file +
                      ") failed to construct with a non-standard exception");
  }
  if (raw == nullptr)
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' returned no object");
  // The deleter owns a reference to the library: it stays loaded while the object lives.
  return std::shared_ptr<PluginObject>(raw, [lib](PluginObject* o) { delete o; });
}

}  // namespace torsim
