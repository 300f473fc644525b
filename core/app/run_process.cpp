// `torsim run` in a process of its own (run_process.hpp).
//
// The two share one anonymous page: whether the command came back, the file
// it streams to, the plugins it loaded, and the plugin that was running when
// something called exit(). The watching process does nothing but wait.
#include "run_process.hpp"

#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

#include "torsim/error.hpp"
#include "torsim/hand_system.hpp"  // running_plugin()

namespace torsim::app {
namespace {

struct Shared {
  std::atomic<int> done{0};  ///< 1: the command came back (its exit status is the process's)
  char partial[4096] = "";   ///< the file being streamed to, "" when none
  char plugin[256] = "";     ///< the plugin that was running when exit() was called
  char loaded[1024] = "";    ///< the plugins loaded, "kind 'name', ..."
};
static_assert(std::atomic<int>::is_always_lock_free);

Shared* g_shared = nullptr;

void copy(char* to, std::size_t n, const char* from) {
  std::size_t i = 0;
  for (; from != nullptr && from[i] != '\0' && i + 1 < n; ++i) to[i] = from[i];
  to[i] = '\0';
}

/// The run's process, when the watching one is gone: its file goes too.
extern "C" void on_parent_gone(int sig) {
  if (g_shared->partial[0] != '\0') unlink(g_shared->partial);
  _exit(128 + sig);
}

/// The run's process, in exit() called before the command came back (a
/// plugin's exit(), most likely): which plugin was running on this thread;
/// then out at once, before the libraries' static objects are destroyed
/// under the threads still using them (the file's writer).
extern "C" void on_early_exit(int status, void*) {
  if (g_shared->done.load() != 0) return;
  copy(g_shared->plugin, sizeof g_shared->plugin, running_plugin());
  _exit(status);
}

bool fatal(int sig) {
  return sig == SIGSEGV || sig == SIGBUS || sig == SIGFPE || sig == SIGILL || sig == SIGABRT;
}

std::string what_was_written() {
  std::string partial = g_shared->partial;
  if (partial.empty()) return "before its file was opened";
  unlink(partial.c_str());
  if (partial.size() > 4 && partial.compare(partial.size() - 4, 4, ".tmp") == 0)
    partial.resize(partial.size() - 4);
  return "nothing written to " + partial;
}

}  // namespace

void run_process_streams_to(const std::string& temporary) {
  if (g_shared == nullptr) return;
  copy(g_shared->partial, sizeof g_shared->partial, temporary.c_str());
  // Again, now that the plugins are loaded: exit handlers run last-registered
  // first, so this one comes before the plugins' static destructors.
  static const bool armed = on_exit(on_early_exit, nullptr) == 0;
  (void)armed;
}

void run_process_loaded(const std::string& plugins) {
  if (g_shared != nullptr) copy(g_shared->loaded, sizeof g_shared->loaded, plugins.c_str());
}

int in_run_process(const std::function<int()>& command) {
  void* page = mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS,
                    -1, 0);
  if (page == MAP_FAILED)
    throw Error(std::string("cannot start the run's process: mmap: ") + std::strerror(errno));
  g_shared = new (page) Shared;
  std::fflush(nullptr);
  // The watching process takes its signals synchronously (sigwaitinfo):
  // blocked from before the fork, so none is missed; the run's process
  // unblocks them at once.
  sigset_t watched, before;
  sigemptyset(&watched);
  for (int s : {SIGINT, SIGTERM, SIGCHLD}) sigaddset(&watched, s);
  sigprocmask(SIG_BLOCK, &watched, &before);
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) {
    sigprocmask(SIG_SETMASK, &before, nullptr);
    throw Error(std::string("cannot start the run's process: fork: ") + std::strerror(errno));
  }
  if (child == 0) {
    sigprocmask(SIG_SETMASK, &before, nullptr);
    struct sigaction gone {};
    gone.sa_handler = on_parent_gone;
    sigemptyset(&gone.sa_mask);
    sigaction(SIGHUP, &gone, nullptr);
    prctl(PR_SET_PDEATHSIG, SIGHUP);
    if (getppid() != parent) _exit(128 + SIGHUP);  // it went before the line above
    on_exit(on_early_exit, nullptr);
    int code = 0;
    try {
      code = command();
    } catch (...) {
      g_shared->done.store(1);  // an error, reported by the caller
      throw;
    }
    g_shared->done.store(1);
    return code;
  }

  // SIGINT/SIGTERM sent by a process (kill, Slurm) go on to the run's; a
  // terminal's (si_code > 0: SI_KERNEL) reached it already. SIGCHLD: is it over?
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(child, &status, WNOHANG);
    if (r == child) break;
    if (r < 0 && errno != EINTR) {
      std::fprintf(stderr, "torsim run: error: lost the run's process (waitpid: %s)\n",
                   std::strerror(errno));
      return 1;
    }
    siginfo_t info{};
    const int sig = sigwaitinfo(&watched, &info);
    if ((sig == SIGINT || sig == SIGTERM) && info.si_code <= 0 && info.si_pid != child)
      kill(child, sig);
  }
  sigprocmask(SIG_SETMASK, &before, nullptr);
  if (WIFEXITED(status) && g_shared->done.load() == 1) return WEXITSTATUS(status);

  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    std::string who = g_shared->plugin[0] != '\0'
                          ? std::string("while running ") + g_shared->plugin
                          : g_shared->loaded[0] != '\0'
                                ? std::string("it had loaded ") + g_shared->loaded
                                : std::string("before any plugin was loaded");
    std::fprintf(stderr,
                 "torsim run: error: the run's process ended with exit status %d before the run "
                 "finished: a plugin called exit() or _Exit() (%s); %s\n",
                 code, who.c_str(), what_was_written().c_str());
    return code != 0 ? code : 1;
  }
  const int sig = WTERMSIG(status);
  const std::string written = what_was_written();
  if (!fatal(sig))  // a fatal signal is named by the run's own handler, with its plugin
    std::fprintf(stderr, "torsim run: the run's process was killed by SIG%s%s; %s\n",
                 sigabbrev_np(sig) != nullptr ? sigabbrev_np(sig) : "?",
                 sig == SIGKILL ? " (the kernel's out-of-memory killer, or kill -9)" : "",
                 written.c_str());
  std::signal(sig, SIG_DFL);
  std::raise(sig);  // the same death as the run's, for the shell and the scheduler
  return 128 + sig;
}

}  // namespace torsim::app
