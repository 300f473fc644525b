#include "torsim/registry.hpp"

#include <elf.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <variant>

#include <nlohmann/json.hpp>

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

namespace {

/// A digest of a file's bytes (FNV-1a over 8-byte words: ~1 ms for all of
/// torsim's plugins), "" if it cannot be read.
std::string content_digest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const std::size_t n = static_cast<std::size_t>(in.gcount());
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, buf + i, 8);
      h = (h ^ w) * 1099511628211ull;
    }
    for (; i < n; ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
  }
  char out[32];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

/// "device inode size digest path" of a regular file, "" if it cannot be
/// read: a library rewritten in place (its size and mtime kept) is another.
std::string file_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return {};
  const std::string digest = content_digest(path);
  if (digest.empty()) return {};
  return std::to_string(st.st_dev) + " " + std::to_string(st.st_ino) + " " +
         std::to_string(st.st_size) + " " + digest + " " + path;
}

/// The path at the end of a file identity ("device inode size digest path").
std::string identity_path(const std::string& id) {
  std::size_t at = 0;
  for (int field = 0; field < 4 && at != std::string::npos; ++field) at = id.find(' ', at + 1);
  return at == std::string::npos ? std::string() : id.substr(at + 1);
}

/// $XDG_CACHE_HOME/torsim/<stem>-<ABI tag> (or ~/.cache/...), "" without a
/// home: one cache per torsim build kind.
std::string cache_file(const std::string& stem) {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir;
  if (xdg && *xdg)
    dir = xdg;
  else if (home && *home)
    dir = fs::path(home) / ".cache";
  else
    return {};
  std::string tag = TORSIM_ABI_TAG;
  std::replace(tag.begin(), tag.end(), '/', '_');
  return (dir / "torsim" / (stem + "-" + tag)).string();
}

std::string probe_cache_file() { return cache_file("probed-v2"); }
/// Libraries the probe failed, unchanged since: "identity<TAB>why" per line.
std::string probe_failures_file() { return cache_file("probe-failed-v2"); }

std::vector<std::string> read_lines(const std::string& file) {
  std::vector<std::string> lines;
  if (file.empty()) return lines;
  std::ifstream in(file);
  std::string line;
  while (lines.size() < 100000 && std::getline(in, line))
    if (!line.empty()) lines.push_back(line);
  return lines;
}

/// Best effort (no cache is no error): written to a temporary name, renamed.
void write_lines(const std::string& file, const std::vector<std::string>& lines) {
  std::error_code ec;
  fs::create_directories(fs::path(file).parent_path(), ec);
  const std::string tmp = file + "." + std::to_string(getpid()) + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    for (const std::string& l : lines) out << l << "\n";
    if (!out) {
      fs::remove(tmp, ec);
      return;
    }
  }
  fs::rename(tmp, file, ec);
  if (ec) fs::remove(tmp, ec);
}

}  // namespace

struct Registry::Library {
  std::string path;
  boost::dll::shared_library lib;
  const PluginHandshake* handshake = nullptr;  ///< set once loaded and checked
  /// Loads the library at `path` and checks its handshake (entry point,
  /// magic, SDK version, ABI, manifest size, a manifest count): "" when it
  /// is a torsim plugin library this torsim can use, else why not.
  std::string open();
};

Registry::~Registry() = default;
Registry::Registry(Registry&&) noexcept = default;
Registry& Registry::operator=(Registry&&) noexcept = default;

std::string Registry::default_plugin_dir() {
  const boost::dll::fs::path self = boost::dll::this_line_location();
  // Normal form: the loader reports the library as its RUNPATH reached it
  // (bin/../lib, or a Python module's ../../..), one folder for every caller.
  return (fs::path(self.string()).parent_path() / "torsim" / "plugins").lexically_normal().string();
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
  std::vector<std::string> files;
  for (const std::string& d : search_path_) scan(d, files);
  // A library that crashes or hangs while it loads (a static initializer, a
  // damaged dynamic section) is found by a child process first: it is listed
  // as a failure, and this process never loads it.
  // Libraries the probe passed before, unchanged since (same device, inode,
  // size and modification time), are not probed again: the cache file says so.
  // Those it failed, unchanged since, fail again without a probe (a library
  // that hangs at load would otherwise cost kProbeSeconds on every command).
  const std::string cache = probe_cache_file(), failed_cache = probe_failures_file();
  std::vector<std::string> ids(files.size()), known = read_lines(cache), to_probe;
  std::vector<std::string> failed_lines = read_lines(failed_cache);
  std::vector<PluginFailure> crashed, remembered;
  for (std::size_t i = 0; i < files.size(); ++i) {
    ids[i] = file_identity(files[i]);
    if (!ids[i].empty() && std::find(known.begin(), known.end(), ids[i]) != known.end()) continue;
    const auto was = std::find_if(failed_lines.begin(), failed_lines.end(), [&](const std::string& l) {
      return !ids[i].empty() && l.rfind(ids[i] + "\t", 0) == 0;
    });
    if (was != failed_lines.end())
      remembered.push_back({files[i], was->substr(ids[i].size() + 1) + " (remembered: the file is unchanged since)"});
    else
      to_probe.push_back(files[i]);
  }
  std::vector<bool> bad(files.size(), false);
  if (!to_probe.empty()) crashed = probe(to_probe);
  if (!crashed.empty() && !failed_cache.empty()) {
    std::vector<std::string> lines;  // the entries still true of their files, and the new ones
    for (const std::string& l : failed_lines) {
      const std::string id = l.substr(0, l.find('\t'));
      if (const std::string path = identity_path(id); !path.empty() && file_identity(path) == id)
        lines.push_back(l);
    }
    for (const PluginFailure& f : crashed)
      if (const std::string id = file_identity(f.file); !id.empty()) lines.push_back(id + "\t" + f.reason);
    write_lines(failed_cache, lines);
  }
  crashed.insert(crashed.end(), remembered.begin(), remembered.end());
  if (!to_probe.empty() && !cache.empty()) {
    std::vector<std::string> passed;  // the entries still true of their files, and the new ones
    for (const std::string& line : known)
      if (const std::string path = identity_path(line); !path.empty() && file_identity(path) == line)
        passed.push_back(line);
    for (std::size_t i = 0; i < files.size(); ++i) {
      const bool failed = std::any_of(crashed.begin(), crashed.end(),
                                      [&](const PluginFailure& f) { return f.file == files[i]; });
      if (!failed && !ids[i].empty() &&
          std::find(passed.begin(), passed.end(), ids[i]) == passed.end())
        passed.push_back(ids[i]);
    }
    write_lines(cache, passed);
  }
  for (PluginFailure f : crashed) {
    bad[static_cast<std::size_t>(std::find(files.begin(), files.end(), f.file) - files.begin())] =
        true;
    seen_.push_back(f.file);
    failures_.push_back(std::move(f));
  }
  for (std::size_t i = 0; i < files.size(); ++i)
    if (!bad[i]) load(files[i]);
  // Failures in the order of the search path, as the files are.
  std::stable_sort(failures_.begin(), failures_.end(),
                   [&](const PluginFailure& a, const PluginFailure& b) {
                     return std::find(files.begin(), files.end(), a.file) <
                            std::find(files.begin(), files.end(), b.file);
                   });
}

void Registry::scan(const std::string& dir, std::vector<std::string>& out) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string fname = e.path().filename().string();
    if (fname.rfind("torsim-plugin-", 0) != 0 || e.path().extension() != ".so") continue;
    std::error_code st_ec;
    if (!fs::is_regular_file(e.path(), st_ec)) {  // a FIFO would block the loader for ever
      const std::string path = e.path().string();
      if (std::find(seen_.begin(), seen_.end(), path) == seen_.end()) {
        seen_.push_back(path);
        failures_.push_back({path, "not a regular file (a FIFO, device or folder named like a "
                                   "plugin): torsim does not load it"});
      }
      continue;
    }
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    const fs::path canon = fs::canonical(f, ec);
    const std::string path = ec ? f : canon.string();
    if (std::find(out.begin(), out.end(), path) == out.end()) out.push_back(path);
  }
}

std::vector<PluginFailure> Registry::probe(const std::vector<std::string>& files) {
  std::vector<PluginFailure> crashed;
  std::size_t from = 0;
  while (from < files.size()) {
    int fd[2];
    if (pipe2(fd, O_CLOEXEC) != 0) return crashed;  // no probe: load as before
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid < 0) {
      close(fd[0]);
      close(fd[1]);
      return crashed;
    }
    if (pid == 0) {
      // The child: load each library in turn (what this process would do),
      // saying which one it starts; a crash leaves that one as the last word.
      close(fd[0]);
      std::signal(SIGINT, SIG_IGN);
      for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
      Registry scratch(Empty{});
      for (std::size_t i = from; i < files.size(); ++i) {
        const std::uint32_t k = static_cast<std::uint32_t>(i);
        if (write(fd[1], &k, sizeof k) != sizeof k) _exit(1);
        scratch.load(files[i]);
      }
      const std::uint32_t end = 0xffffffffu;
      _exit(write(fd[1], &end, sizeof end) == sizeof end ? 0 : 1);
    }
    close(fd[1]);
    long current = -1;
    bool finished = false, hung = false;
    while (true) {
      pollfd p{fd[0], POLLIN, 0};
      const int n = poll(&p, 1, kProbeSeconds * 1000);
      if (n == 0) {  // one library takes too long to load
        hung = true;
        kill(pid, SIGKILL);
        break;
      }
      if (n < 0) {
        if (errno == EINTR) continue;
        break;
      }
      std::uint32_t k = 0;
      const ssize_t r = read(fd[0], &k, sizeof k);
      if (r < 0 && errno == EINTR) continue;
      if (r != sizeof k) break;
      if (k == 0xffffffffu) {
        finished = true;
        break;
      }
      current = static_cast<long>(k);
    }
    close(fd[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (finished || current < 0) break;
    const std::string& file = files[static_cast<std::size_t>(current)];
    std::string why;
    if (hung)
      why = "did not finish loading within " + std::to_string(kProbeSeconds) +
            " s (a static initializer that hangs?)";
    else if (WIFSIGNALED(status))
      why = std::string("crashed while loading (") + "SIG" +
            (sigabbrev_np(WTERMSIG(status)) ? sigabbrev_np(WTERMSIG(status)) : "?") +
            ", in a static initializer or in the plugin's manifest)";
    else
      why = "exited the process while loading (status " +
            std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    crashed.push_back({file, "cannot load the shared object: it " + why +
                                 "; torsim does not load it (the other plugins are unaffected)"});
    from = static_cast<std::size_t>(current) + 1;
  }
  return crashed;
}

namespace {
/// a-z first, then a-z, 0-9 and single inner hyphens: "paper-consistent", "rk4".
bool valid_plugin_name(const std::string& n) {
  if (n.empty() || n.size() > 64 || !(n[0] >= 'a' && n[0] <= 'z') || n.back() == '-') return false;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const char c = n[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || (c == '-' && n[i - 1] != '-');
    if (!ok) return false;
  }
  return true;
}
}  // namespace

namespace {
/// What to do about a handshake that does not match: the part of the ABI tag
/// ("gcc-X.Y/libstdc++-N/cxx-YYYYMM") that differs says which.
std::string abi_advice(std::uint32_t api, const std::string& theirs) {
  if (api != kApiVersion)
    return "Rebuild the plugin against this SDK (find_package(torsim) of this install).";
  auto part = [](const std::string& tag, const char* key) {
    const std::size_t at = tag.find(key);
    if (at == std::string::npos) return std::string();
    const std::size_t end = tag.find('/', at);
    return tag.substr(at + std::strlen(key), end == std::string::npos ? std::string::npos : end - at - std::strlen(key));
  };
  const std::string ours = TORSIM_ABI_TAG;
  std::string advice;
  if (part(theirs, "cxx-") != part(ours, "cxx-"))
    advice += "It was compiled as C++ " + part(theirs, "cxx-") + " (__cplusplus), torsim as " +
              part(ours, "cxx-") +
              " (C++20): build it with -std=c++20 (CMAKE_CXX_STANDARD 20; linking torsim::sdk asks "
              "for it, a higher CMAKE_CXX_STANDARD overrides that). ";
  if (part(theirs, "gcc-") != part(ours, "gcc-") || part(theirs, "libstdc++-") != part(ours, "libstdc++-"))
    advice += "It was compiled by another compiler or standard library (" + theirs + "): build it with "
              "the compiler torsim was built with (" + ours + "). ";
  if (advice.empty()) advice = "Rebuild the plugin against this SDK. ";
  advice.pop_back();
  return advice;
}
}  // namespace

std::string Registry::Library::open() {
  if (const std::string bad = check_elf(path); !bad.empty())
    return "cannot load the shared object: " + bad;
  try {
    lib.load(path, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    return std::string("cannot load the shared object: ") + e.what();
  }
  if (!lib.has("torsim_plugin_entry"))
    return "not a torsim plugin: no 'torsim_plugin_entry' entry point";
  const PluginHandshake* h = nullptr;
  try {
    h = lib.get_alias<const PluginHandshake*()>("torsim_plugin_entry")();
  } catch (const std::exception& e) {
    return std::string("entry point failed: ") + e.what();
  }
  if (h == nullptr || h->magic != kHandshakeMagic)
    return "entry point returned no valid torsim handshake";
  const std::string abi = h->abi_tag ? h->abi_tag : "(none)";
  if (h->api_version != kApiVersion || abi != TORSIM_ABI_TAG ||
      h->manifest_size != sizeof(PluginManifest)) {
    std::ostringstream m;
    m << "built against another torsim SDK: plugin has API version " << h->api_version << ", ABI '"
      << abi << "', manifest size " << h->manifest_size << "; this torsim has API version "
      << kApiVersion << ", ABI '" << TORSIM_ABI_TAG << "', manifest size " << sizeof(PluginManifest)
      << ". " << abi_advice(h->api_version, abi);
    return m.str();
  }
  if (h->manifests == nullptr || h->manifest_count == 0 || h->manifest_count > 1000)
    return "the handshake lists no plugins";
  handshake = h;
  return {};
}


std::shared_ptr<Registry::Library> Registry::claim(const std::string& file) {
  std::error_code ec;
  const fs::path canon = fs::canonical(file, ec);
  const std::string path = ec ? file : canon.string();
  if (std::find(seen_.begin(), seen_.end(), path) != seen_.end()) return nullptr;
  seen_.push_back(path);
  auto library = std::make_shared<Library>();
  library->path = path;
  return library;
}

void Registry::load(const std::string& file) {
  const std::shared_ptr<Library> library = claim(file);
  if (!library) return;
  const std::string& path = library->path;
  if (std::string why = library->open(); !why.empty()) {
    failures_.push_back({path, std::move(why)});
    return;
  }
  const PluginHandshake* h = library->handshake;
  // Every manifest names its plugin with a lowercase identifier: what a config
  // can name. A library of one plugin is named after it,
  // torsim-plugin-<kind>-<name>.so (what torsim_add_plugin builds): what a
  // config's plugin is found by when the library is refused. A library of
  // several (torsim_add_plugin_library) is torsim-plugin-<name>.so.
  const std::string given = fs::path(file).filename().string();
  const std::uint32_t count = h->manifest_count;
  for (std::uint32_t k = 0; k < count; ++k) {
    const PluginManifest& man = h->manifests[k];
    const std::string name = man.name ? man.name : "";
    if (!is_known(man.kind)) {
      failures_.push_back({path, "the manifest of '" + name + "' gives the kind value " +
                                     std::to_string(index_of(man.kind)) +
                                     ", which is none of this torsim's kinds (" +
                                     plugin_kind_names() + ")"});
      return;
    }
    if (!valid_plugin_name(name)) {
      failures_.push_back({path, "the manifest names the plugin '" + name +
                                     "': a plugin name is a lowercase identifier (a-z, 0-9 and "
                                     "inner hyphens, starting with a letter)"});
      return;
    }
    for (std::uint32_t j = 0; j < k; ++j)
      if (h->manifests[j].kind == man.kind && name == h->manifests[j].name) {
        failures_.push_back({path, "the library lists " + std::string(to_string(man.kind)) +
                                       " plugin '" + name + "' twice"});
        return;
      }
  }
  if (count == 1) {
    const PluginManifest& man = h->manifests[0];
    const std::string expected =
        std::string("torsim-plugin-") + to_string(man.kind) + "-" + man.name + ".so";
    if (given != expected) {
      failures_.push_back({path, "the manifest says " + std::string(to_string(man.kind)) +
                                     " plugin '" + man.name + "' but the file is named " + given +
                                     ": it must be " + expected +
                                     " (torsim_add_plugin names it so; rename the file or fix "
                                     "TORSIM_PLUGIN's kind and name)"});
      return;
    }
  }
  std::vector<PluginInfo> infos;
  for (std::uint32_t k = 0; k < count; ++k) {
    const PluginManifest& man = h->manifests[k];
    PluginInfo info;
    info.name = man.name;
    info.kind = man.kind;
    info.version = man.version ? man.version : "";
    info.summary = man.summary ? man.summary : "";
    info.file = path;
    try {
      info.params = man.params();
    } catch (const std::exception& e) {
      failures_.push_back({path, "parameter declaration of " + std::string(to_string(man.kind)) +
                                     " plugin '" + info.name + "' threw: " + e.what()});
      return;
    }
    infos.push_back(std::move(info));
  }
  add(std::move(infos), library);
}

void Registry::add(std::vector<PluginInfo> infos, const std::shared_ptr<Library>& library) {
  for (std::size_t k = 0; k < infos.size(); ++k) {
    PluginInfo& info = infos[k];
    for (PluginInfo& other : plugins_) {
      if (other.kind == info.kind && other.name == info.name) {
        other.conflicts.push_back(info.file);
        info.conflicts.push_back(other.file);
      }
    }
    plugins_.push_back(std::move(info));
    libraries_.push_back(library);
    manifest_index_.push_back(static_cast<std::uint32_t>(k));
  }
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
      m += ". Keep one: remove the other file, or take its folder off TORSIM_PLUGIN_PATH / "
           "plugin_path (a plugin installed into torsim and also on the path from its build "
           "folder, most likely; `torsim plugins` lists the folders searched)";
      throw PluginError(m);
    }
    return p;
  }
  // A file that would have provided it but was refused: say so, and why.
  const std::string expected = std::string("torsim-plugin-") + to_string(kind) + "-" + name + ".so";
  for (const PluginFailure& f : failures_)
    if (fs::path(f.file).filename() == expected)
      throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' is in " + f.file +
                        ", but torsim refused that file: " + f.reason);
  std::string m = std::string("unknown ") + to_string(kind) + " plugin '" + name + "'; available: ";
  const std::vector<std::string> avail = names(kind);
  if (avail.empty()) m += "(none)";
  for (std::size_t i = 0; i < avail.size(); ++i) m += (i ? ", " : "") + avail[i];
  m += " (searched:";
  for (const std::string& d : search_path_) m += " " + d;
  m += ")";
  // Refused files may hold it under another file name: their manifests were
  // never read, so say which files were refused and why.
  if (!failures_.empty()) {
    m += "; torsim refused " + std::to_string(failures_.size()) +
         (failures_.size() == 1 ? " library" : " libraries") + " on that path, which may provide it:";
    std::size_t shown = 0;
    for (const PluginFailure& f : failures_) {
      if (shown++ == 3) {
        m += " ... (torsim plugins lists them all)";
        break;
      }
      m += " " + f.file + " (" + f.reason.substr(0, 160) + (f.reason.size() > 160 ? "..." : "") + ")";
    }
  }
  throw PluginError(m);
}

std::shared_ptr<PluginObject> Registry::create(PluginKind kind, const std::string& name,
                                               const ParamSet& params) const {
  const PluginInfo& info = find(kind, name);
  const std::size_t idx = static_cast<std::size_t>(&info - plugins_.data());
  std::shared_ptr<Library> lib = libraries_[idx];
  const std::uint32_t k = manifest_index_[idx];
  PluginObject* raw = nullptr;
  try {
    raw = lib->handshake->manifests[k].create(params);
  } catch (const std::bad_alloc&) {  // out of memory, not a plugin's error: the study says so
    throw OutOfMemoryError(std::string(to_string(kind)) + " plugin '" + name + "' (" + info.file +
                           ") ran out of memory while it was constructed");
  } catch (const std::exception& e) {
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' (" + info.file +
                      ") failed to construct: " + e.what());
  } catch (...) {
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' (" + info.file +
                      ") failed to construct with a non-standard exception");
  }
  if (raw == nullptr)
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' returned no object");
  if (raw->kind() != kind) {
    const PluginKind made = raw->kind();
    delete raw;
    throw PluginError(std::string(to_string(kind)) + " plugin '" + name + "' (" + info.file +
                      ") made an object of another kind (a " + to_string(made) +
                      " plugin): it does not implement the " + to_string(kind) + " interface");
  }
  // The deleter owns a reference to the library: it stays loaded while the object lives.
  return std::shared_ptr<PluginObject>(raw, [lib](PluginObject* o) { delete o; });
}

}  // namespace torsim
