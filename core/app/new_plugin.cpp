// `torsim new-plugin KIND NAME [DIR]`: writes a one-plugin project that
// builds against the installed torsim and passes the test kit as written
// (core/app/scaffold/: the templates, one model per kind, embedded at build
// time). tests/cmake_export/new_plugin.sh builds and runs one of each kind.
#include "new_plugin.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "torsim/error.hpp"
#include "torsim/plugin_kinds.hpp"
#include "torsim/registry.hpp"

namespace torsim {
// The templates (core/app/scaffold/*.in, embedded by cmake/EmbedText.cmake).
extern const char* const kScaffoldCMakeLists;
extern const char* const kScaffoldRegister;
extern const char* const kScaffoldConfig;
extern const char* const kScaffoldReadme;
#define TORSIM_SCAFFOLD_KIND(k)                  \
  extern const char* const kScaffold_##k##_hpp;  \
  extern const char* const kScaffold_##k##_cpp;  \
  extern const char* const kScaffold_##k##_test;
TORSIM_SCAFFOLD_KIND(normal)
TORSIM_SCAFFOLD_KIND(torsion)
TORSIM_SCAFFOLD_KIND(tangential)
TORSIM_SCAFFOLD_KIND(controller)
TORSIM_SCAFFOLD_KIND(integrator)
TORSIM_SCAFFOLD_KIND(shape)
#undef TORSIM_SCAFFOLD_KIND
}  // namespace torsim

namespace torsim::app {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

struct KindTemplate {
  const char *hpp, *cpp, *test;
  const char* base;     ///< the shipped config it derives from
  const char* set;      ///< the config's set: lines that use the plugin (@NAME@ substituted)
  const char* summary;  ///< the plugin's summary line
};

const std::map<std::string, KindTemplate>& templates() {
  static const std::map<std::string, KindTemplate> t = {
      {"normal",
       {kScaffold_normal_hpp, kScaffold_normal_cpp, kScaffold_normal_test, "paper-ramps.yaml",
        "  contact.normal: {plugin: @NAME@}\n",
        "linear spring and dashpot, clamped to push only (torsim new-plugin)"}},
      {"torsion",
       {kScaffold_torsion_hpp, kScaffold_torsion_cpp, kScaffold_torsion_test, "paper-ramps.yaml",
        "  contact.torsion: {plugin: @NAME@}\n",
        "spin spring-damper about the contact normal (torsim new-plugin)"}},
      {"tangential",
       {kScaffold_tangential_hpp, kScaffold_tangential_cpp, kScaffold_tangential_test,
        "paper-ramps.yaml", "  contact.tangential: {plugin: @NAME@}\n  contact.friction.mu: 2\n",
        "bristle friction patch sliding in the face plane (torsim new-plugin)"}},
      {"controller",
       {kScaffold_controller_hpp, kScaffold_controller_cpp, kScaffold_controller_test,
        "paper-ramps.yaml", "  controller: {plugin: @NAME@}\n",
        "squeeze with the grasp force and twist the fingertips, joint data only (torsim "
        "new-plugin)"}},
      {"integrator",
       {kScaffold_integrator_hpp, kScaffold_integrator_cpp, kScaffold_integrator_test,
        "paper.yaml", "  integrator: {plugin: @NAME@, params: {dt: 1.0e-4}}\n",
        "explicit midpoint rule, second order, fixed step (torsim new-plugin)"}},
      {"shape",
       {kScaffold_shape_hpp, kScaffold_shape_cpp, kScaffold_shape_test, "paper.yaml",
        "  object.shape: {plugin: @NAME@}\n",
        "a solid ball of radius R (torsim new-plugin)"}},
  };
  return t;
}

std::string substitute(std::string text, const std::map<std::string, std::string>& vars) {
  for (const auto& [key, value] : vars) {
    const std::string mark = "@" + key + "@";
    for (std::size_t at = text.find(mark); at != std::string::npos;
         at = text.find(mark, at + value.size()))
      text.replace(at, mark.size(), value);
  }
  return text;
}

/// The shipped configs and the guide: beside an installed torsim
/// (<prefix>/share/torsim, from /proc/self/exe), else the source tree's.
struct Shipped {
  fs::path configs, guide, prefix;  ///< prefix empty outside an install
};

Shipped shipped() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  Shipped s;
  if (!ec) {
    const fs::path prefix = exe.parent_path().parent_path();
    const fs::path configs = prefix / TORSIM_INSTALL_DATADIR / "torsim" / "configs";
    if (fs::is_regular_file(configs / "paper.yaml", ec)) {
      s.configs = configs;
      s.prefix = prefix;
      s.guide = prefix / TORSIM_INSTALL_DATADIR / "doc" / "torsim" / "writing-plugins.md";
      return s;
    }
  }
  const fs::path src = TORSIM_SOURCE_DIR;
  if (fs::is_regular_file(src / "configs" / "paper.yaml", ec)) {
    s.configs = src / "configs";
    s.guide = src / "docs" / "writing-plugins.md";
    return s;
  }
  throw Error("torsim new-plugin: cannot find torsim's configs (neither beside this torsim, in " +
              (exe.parent_path().parent_path() / TORSIM_INSTALL_DATADIR / "torsim/configs")
                  .string() +
              ", nor in its source tree " + src.string() + ")");
}

}  // namespace

int new_plugin_command(const std::vector<std::string>& args) {
  po::options_description opts("torsim new-plugin KIND NAME [DIR]");
  opts.add_options()("help,h", "show this help");
  po::options_description all;
  std::vector<std::string> pos;
  all.add(opts).add_options()("pos", po::value(&pos));
  po::positional_options_description p;
  p.add("pos", -1);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(all).positional(p).run(), vm);
  po::notify(vm);
  const std::string kinds = plugin_kind_names();
  if (vm.count("help")) {
    std::cout << opts
              << "\nWrites a one-plugin project in DIR (default: ./NAME): the model's sources, "
                 "its CMake\n(find_package(torsim), torsim_add_plugin), a test that runs the "
                 "torsim test kit on it,\nand a config that runs the paper scenario with it. "
                 "It builds and passes the kit as\nwritten; change the law from there. KIND: " +
                     kinds + "\n";
    return 0;
  }
  if (pos.size() < 2 || pos.size() > 3) {
    std::cerr << "torsim new-plugin: give KIND NAME [DIR] (KIND: " << kinds
              << "; see torsim new-plugin --help)\n";
    return 2;
  }
  const std::string kind = pos[0], name = pos[1];
  const auto k = plugin_kind_named(kind);
  if (!k) throw Error("unknown kind '" + kind + "' (" + kinds + ")");
  static const std::regex valid("[a-z][a-z0-9]*(-[a-z0-9]+)*");
  if (!std::regex_match(name, valid) || name.size() > 48)
    throw Error("the name '" + name +
                "' is not a plugin name: lower-case letters and digits in words joined by '-', "
                "starting with a letter, at most 48 characters (e.g. my-spin)");
  {
    const Registry reg;
    for (const PluginInfo& info : reg.plugins())
      if (info.kind == *k && info.name == name)
        throw Error("a " + kind + " plugin named '" + name + "' exists already (" +
                    info.file + "): choose another name, or two files would provide it");
  }
  const fs::path dir = pos.size() == 3 ? fs::path(pos[2]) : fs::path(name);
  std::error_code ec;
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec)))
    throw Error("" + dir.string() +
                " exists and is not an empty folder: give a new folder (nothing was written)");

  std::string file = name, cls;
  std::replace(file.begin(), file.end(), '-', '_');
  bool up = true;
  for (char c : name) {
    if (c == '-') {
      up = true;
      continue;
    }
    cls += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    up = false;
  }
  const KindTemplate& t = templates().at(kind);
  const Shipped s = shipped();
  std::string kind_enum = kind;
  kind_enum[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(kind_enum[0])));
  std::map<std::string, std::string> vars = {
      {"NAME", name},
      {"FILE", file},
      {"CLASS", cls},
      {"KIND", kind},
      {"KIND_ENUM", kind_enum},
      {"SUMMARY", t.summary},
      {"TORSIM_VERSION", TORSIM_VERSION_MAJOR_MINOR},
      {"BASE", (s.configs / t.base).string()},
      {"PREFIX_HINT", s.prefix.empty() ? "<the prefix torsim is installed in>" : s.prefix.string()},
      {"GUIDE", s.guide.string()},
      {"BUILD_DIR", (fs::absolute(dir) / "build").lexically_normal().string()},
  };
  vars["SET"] = substitute(t.set, {{"NAME", name}});

  const std::vector<std::pair<fs::path, const char*>> files = {
      {"CMakeLists.txt", kScaffoldCMakeLists},
      {"README.md", kScaffoldReadme},
      {fs::path("src") / (file + ".hpp"), t.hpp},
      {fs::path("src") / (file + ".cpp"), t.cpp},
      {fs::path("src") / "register.cpp", kScaffoldRegister},
      {fs::path("test") / (file + "_test.cpp"), t.test},
      {fs::path("configs") / (file + ".yaml"), kScaffoldConfig},
  };
  const bool made_dir = !fs::exists(dir, ec);
  try {
    for (const auto& [rel, text] : files) {
      const fs::path path = dir / rel;
      fs::create_directories(path.parent_path(), ec);
      if (ec) throw Error("cannot make " + path.parent_path().string() + ": " + ec.message());
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      const std::string body = substitute(text, vars);
      out << body;
      out.close();
      if (!out) throw Error("cannot write " + path.string());
    }
  } catch (...) {  // nothing half-written is left
    if (made_dir) {
      fs::remove_all(dir, ec);
    } else {
      for (const char* sub : {"CMakeLists.txt", "README.md", "src", "test", "configs"})
        fs::remove_all(dir / sub, ec);
    }
    throw;
  }
  std::cout << "torsim new-plugin: the " << kind << " plugin '" << name << "' in " << dir.string()
            << "/\n";
  for (const auto& f : files) std::cout << "  " << (dir / f.first).string() << "\n";
  std::cout << "next:\n  cmake -S " << dir.string() << " -B " << (dir / "build").string()
            << " -DCMAKE_PREFIX_PATH=" << vars["PREFIX_HINT"] << "\n  cmake --build "
            << (dir / "build").string() << " && ctest --test-dir " << (dir / "build").string()
            << "\n  torsim run " << (dir / "configs" / (file + ".yaml")).string() << "\n";
  return 0;
}

}  // namespace torsim::app
