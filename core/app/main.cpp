// `torsim`: the help, --version and `plugins` here, with torsim::core alone;
// `run` here too (run_command.cpp), its file written by libtorsim_commands.so;
// the other commands that read or write files are in that module
// (commands.cpp), loaded when one of them is named.
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "torsim/error.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_writer.hpp"  // git_commit() (torsim::core)
#include "cli.hpp"
#include "memory.hpp"
#include "new_plugin.hpp"
#include "plugins_json.hpp"
#include "run_command.hpp"
#include "run_process.hpp"

namespace po = boost::program_options;
using namespace torsim;

namespace {

const char* kUsage =
    "torsim: simulate a dual soft-fingered hand with torsional fingertips\n"
    "\n"
    "usage: torsim <command> [options]\n"
    "\n"
    "commands:\n"
    "  run CONFIG [-o FILE] [--set key=value ...]   run one simulation into HDF5\n"
    "  plugins [--kind K] [--json]                   list the plugins found\n"
    "  study STUDY [-o FILE] [--jobs N] [--resume] [--shard K/N]\n"
    "                                                run a parameter study into one HDF5 file\n"
    "  merge FILE... -o OUT [--partial]              join study shards into one study file\n"
    "  status STUDY [--shards N] [--dir DIR]         what is done, failed, missing, per shard\n"
    "  view FILE [-o PAGE.html] [--run K] [--fps N] [--video FILE.mp4]\n"
    "                                                a self-contained 3-D replay of a run (HTML, video)\n"
    "  new-plugin KIND NAME [DIR]                    write a one-plugin project (sources, CMake,\n"
    "                                                a kit test, a config) that builds as written\n"
    "\n"
    "torsim <command> --help shows the options of a command.\n";

int cmd_plugins(const std::vector<std::string>& args) {
  po::options_description opts("torsim plugins [options]");
  std::string kind;
  const std::string kinds_help = "only plugins of this kind: " + plugin_kind_names();
  opts.add_options()("help,h", "show this help")("kind", po::value(&kind), kinds_help.c_str())(
      "json", "machine-readable output");
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << opts;
    return 0;
  }
  if (!kind.empty() && !plugin_kind_named(kind)) {
    std::cerr << "torsim plugins: unknown kind '" << kind << "' (" << plugin_kind_names() << ")\n";
    return 2;
  }
  const Registry reg;
  if (vm.count("json")) {
    std::cout << app::plugins_json(reg, kind) << "\n";
    return 0;
  }
  for (const PluginInfo& p : reg.plugins()) {
    if (!kind.empty() && kind != to_string(p.kind)) continue;
    std::cout << to_string(p.kind) << " " << p.name << " " << p.version << "  " << p.summary
              << "\n  file: " << p.file << "\n";
    for (const std::string& c : p.conflicts)
      std::cout << "  CONFLICT: also provided by " << c << "\n";
    for (const ParamSpec& s : p.params)
      std::cout << "    " << s.name << " (" << to_string(s.type)
                << (s.unit.empty() ? "" : ", " + s.unit) << ") default "
                << format_value(s.default_value) << ", " << describe_range(s) << ": " << s.doc
                << "\n";
  }
  for (const PluginFailure& f : reg.failures())
    std::cout << "FAILED " << f.file << "\n  " << f.reason << "\n";
  return 0;
}

/// Runs `cmd` (one of app::kFileCommands) in libtorsim_commands.so.
int file_command(const std::string& cmd, int argc, char** argv) {
  std::string error;
  using Command = int (*)(const char*, int, char**);
  auto command = reinterpret_cast<Command>(app::commands_module_symbol("torsim_command", error));
  if (command == nullptr) {
    std::cerr << "torsim " << cmd << ": error: " << error << "\n";
    return 1;
  }
  return command(cmd.c_str(), argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  const auto main_entered = std::chrono::steady_clock::now();
  torsim::app::retain_freed_memory();
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string cmd = argv[1];
  const bool module_command = std::any_of(std::begin(app::kFileCommands), std::end(app::kFileCommands),
                                          [&](const char* c) { return cmd == c; });
  if (module_command || cmd == "run") app::heap_on_huge_pages();  // the commands writing files
  if (cmd == "run") app::one_arena();  // its file's module is loaded by a second thread
  if (module_command) return file_command(cmd, argc - 2, argv + 2);
  const std::vector<std::string> args(argv + 2, argv + argc);
  if (cmd == "run")  // in a process of its own, watched by this one (run_process.hpp)
    return app::guarded(cmd, [&] {
      return app::in_run_process([&] { return app::run_command(args, main_entered); });
    });
  return app::guarded(cmd, [&] {
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << kUsage;
      return 0;
    }
    if (cmd == "--version") {
      std::cout << "torsim (git " << git_commit() << "), plugin API " << kApiVersion << "\n";
      return 0;
    }
    if (cmd == "plugins") return cmd_plugins(args);
    if (cmd == "new-plugin") return app::new_plugin_command(args);
    std::cerr << "torsim: unknown command '" << cmd << "'\n\n" << kUsage;
    return 2;
  });
}
