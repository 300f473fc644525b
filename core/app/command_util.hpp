// What the CLI's commands share beside their error reporting (cli.hpp):
// `torsim run` (run_command.cpp, in the executable) and the module's
// commands (commands.cpp): the crash message, the stop on a signal, the CF
// history line, option parsing.
// Each of the two includes it once (their own copies of the handlers' state).
#pragma once

#include <unistd.h>

#include <atomic>
#include <boost/program_options.hpp>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "torsim/hand_system.hpp"

namespace torsim::app {
namespace {

namespace po = boost::program_options;

/// A fatal signal (a plugin's bug, most likely): say which plugin was running
/// in the thread that took it, then die of the signal as before. The first
/// thread to crash speaks; another crashing meanwhile waits for the end.
std::atomic<bool> g_crashing{false};
char g_partial_file[4096] = "";  ///< the file a run is streaming to, removed on a crash
extern "C" void on_fatal_signal(int sig) {
  if (g_crashing.exchange(true)) {
    for (;;) pause();
  }
  char msg[512] = "torsim: fatal signal ";
  auto add = [&](const char* t) {
    const std::size_t n = std::strlen(msg), m = std::strlen(t);
    if (n + m < sizeof msg) std::memcpy(msg + n, t, m + 1);
  };
  add(sig == SIGSEGV   ? "SIGSEGV"
      : sig == SIGBUS  ? "SIGBUS"
      : sig == SIGFPE  ? "SIGFPE"
      : sig == SIGILL  ? "SIGILL"
                       : "SIGABRT");
  if (const char* p = running_plugin()) {
    add(" while running ");
    add(p);
    add(" (a bug in that plugin: run it through its test kit)\n");
  } else {
    add(" outside the plugins\n");
  }
  (void)!write(STDERR_FILENO, msg, std::strlen(msg));
  if (g_partial_file[0] != '\0') unlink(g_partial_file);  // the run's unfinished OUT.tmp
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void name_the_plugin_on_a_crash() {
  // On an alternate stack: a plugin that overflows the stack is named too.
  static char alt[64 * 1024];
  stack_t ss{};
  ss.ss_sp = alt;
  ss.ss_size = sizeof alt;
  sigaltstack(&ss, nullptr);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
    struct sigaction a {};
    a.sa_handler = on_fatal_signal;
    sigemptyset(&a.sa_mask);
    a.sa_flags = SA_NODEFER | SA_ONSTACK;
    sigaction(sig, &a, nullptr);
  }
}

std::atomic<bool> g_run_stop{false};
std::atomic<int> g_run_signal{0};
/// SIGINT/SIGTERM for `torsim run` and `torsim merge`: the first asks the
/// command to stop at its next step (or input); a second one stops it at once,
/// whatever it is doing (a plugin that hangs): the unfinished OUT.tmp is
/// removed and the exit status is 128 + the signal.
extern "C" void on_run_signal(int sig) {
  if (g_run_stop.exchange(true)) {
    if (g_partial_file[0] != '\0') unlink(g_partial_file);
    static const char msg[] = "torsim: stopped at once by a second signal (nothing written)\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(128 + sig);
  }
  g_run_signal = sig;
}

/// The CF `history` line: when, and the command.
std::string history_line(const std::vector<std::string>& args, const char* cmd) {
  char when[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::string line = std::string(when) + " torsim " + cmd;
  for (const std::string& a : args) line += " " + a;
  return line;
}

/// Parses a command's options with one positional argument (`name`, of
/// `count` values, -1 for any number) stored by `store`.
template <class T>
po::variables_map parse(const std::vector<std::string>& args, const po::options_description& opts,
                        const char* name, int count, T* store) {
  po::options_description hidden;
  hidden.add_options()(name, po::value(store));
  po::options_description all;
  all.add(opts).add(hidden);
  po::positional_options_description pos;
  pos.add(name, count);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  po::notify(vm);
  return vm;
}

}  // namespace
}  // namespace torsim::app
