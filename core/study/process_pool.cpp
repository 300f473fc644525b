#include "process_pool.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "torsim/error.hpp"
#include "torsim/hand_system.hpp"

// A sanitizer reserves terabytes of address space: no RLIMIT_AS under one.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TORSIM_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define TORSIM_SANITIZED 1
#endif
#endif
#ifndef TORSIM_SANITIZED
#define TORSIM_SANITIZED 0
#endif

namespace torsim::study_detail {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kSlot = 256;  ///< bytes of shared page per child: the plugin's name

/// The child's slot of the shared page, and the stack its handlers run on
/// (a plugin that overflows its stack still gets named).
char* g_slot = nullptr;

void note_plugin() {
  if (g_slot == nullptr) return;
  const char* p = running_plugin();
  std::size_t i = 0;
  if (p != nullptr)
    for (; p[i] != '\0' && i + 1 < kSlot; ++i) g_slot[i] = p[i];
  g_slot[i] = '\0';
}

extern "C" void child_on_fatal(int sig) {
  note_plugin();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

extern "C" void child_on_where(int) { note_plugin(); }

/// exit() in a worker (its own loop leaves by _exit): a plugin's, named, and
/// out before the static objects are destroyed.
extern "C" void child_on_exit(int status, void*) {
  note_plugin();
  _exit(status);
}

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool write_str(int fd, const std::string& s) {
  const std::uint64_t n = s.size();
  return write_all(fd, &n, sizeof n) && write_all(fd, s.data(), s.size());
}

bool read_str(int fd, std::string& s) {
  std::uint64_t n = 0;
  if (!read_all(fd, &n, sizeof n) || n > (std::uint64_t(1) << 40)) return false;
  s.resize(n);
  return read_all(fd, s.data(), n);
}

/// A reply: kind 0 (bytes, warning) or 1 (an error message).
enum : std::uint8_t { kReply = 0, kError = 1 };

struct Child {
  pid_t pid = -1;
  int to = -1, from = -1;  ///< task pipe (parent writes), reply pipe (parent reads)
  long task = -1;          ///< the task it computes, −1: idle
  Clock::time_point start;
  bool asked = false;  ///< SIGUSR1 sent (a timeout is near)
  Clock::time_point asked_at;
};

}  // namespace

std::string signal_name(int sig) {
  if (const char* a = sigabbrev_np(sig)) return std::string("SIG") + a;
  return "signal " + std::to_string(sig);
}

struct ProcessPool::Impl {
  int jobs;
  double memory_mb, timeout_s;
  std::size_t tasks;
  const std::atomic<bool>* stop;
  const std::atomic<bool>* abandon;
  std::vector<Child> children;
  char* page = nullptr;  ///< jobs × kSlot bytes shared with the children
  pid_t parent = getpid();

  char* slot(std::size_t j) const { return page + j * kSlot; }

  [[noreturn]] void child_main(std::size_t j, int in, int out, const Work& work) {
    // Ctrl-C and SIGTERM are the parent's to handle: the task in hand finishes.
    std::signal(SIGINT, SIG_IGN);
    std::signal(SIGTERM, SIG_IGN);
    std::signal(SIGPIPE, SIG_DFL);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(1);
    g_slot = slot(j);
    static char alt[64 * 1024];
    stack_t ss{};
    ss.ss_sp = alt;
    ss.ss_size = sizeof alt;
    sigaltstack(&ss, nullptr);
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
      struct sigaction a {};
      a.sa_handler = child_on_fatal;
      sigemptyset(&a.sa_mask);
      a.sa_flags = SA_ONSTACK | SA_RESETHAND;
      sigaction(sig, &a, nullptr);
    }
    struct sigaction w {};
    w.sa_handler = child_on_where;
    sigemptyset(&w.sa_mask);
    w.sa_flags = SA_RESTART;
    sigaction(SIGUSR1, &w, nullptr);
    on_exit(child_on_exit, nullptr);
#if !TORSIM_SANITIZED
    if (memory_mb > 0) {
      const auto bytes = static_cast<rlim_t>(memory_mb * 1048576.0);
      rlimit lim{bytes, bytes};
      setrlimit(RLIMIT_AS, &lim);
    }
#endif
    std::uint64_t task = 0;
    while (read_all(in, &task, sizeof task)) {
      std::uint8_t kind = kReply;
      std::string bytes, warning;
      try {
        bytes = work(static_cast<std::size_t>(task), warning);
      } catch (const std::exception& e) {
        kind = kError;
        bytes = e.what();
      } catch (...) {
        kind = kError;
        bytes = "a run's worker failed with a non-standard exception";
      }
      if (!write_all(out, &kind, 1) || !write_str(out, bytes) || !write_str(out, warning)) _exit(1);
    }
    _exit(0);
  }

  void spawn(std::size_t j, const Work& work) {
    int a[2], b[2];
    if (pipe2(a, O_CLOEXEC) != 0) throw Error(std::string("cannot make a pipe: ") + strerror(errno));
    if (pipe2(b, O_CLOEXEC) != 0) {
      close(a[0]);
      close(a[1]);
      throw Error(std::string("cannot make a pipe: ") + strerror(errno));
    }
    std::fflush(nullptr);  // nothing buffered is written twice
    const pid_t pid = fork();
    if (pid < 0) {
      for (int fd : {a[0], a[1], b[0], b[1]}) close(fd);
      throw Error(std::string("cannot start a worker process (fork): ") + strerror(errno));
    }
    if (pid == 0) {
      // The other children's pipes stay with the parent: each child must see
      // its own task pipe close when the parent closes it.
      for (const Child& c : children) {
        if (c.to >= 0) close(c.to);
        if (c.from >= 0) close(c.from);
      }
      close(a[1]);
      close(b[0]);
      child_main(j, a[0], b[1], work);
    }
    close(a[0]);
    close(b[1]);
    Child& c = children[j];
    c = Child{};
    c.pid = pid;
    c.to = a[1];
    c.from = b[0];
    std::memset(slot(j), 0, kSlot);
  }

  /// Closes its pipes, reaps it; the wait status.
  int reap(Child& c, bool kill_it) {
    if (c.to >= 0) close(c.to);
    if (c.from >= 0) close(c.from);
    c.to = c.from = -1;
    int status = 0;
    if (c.pid > 0) {
      if (kill_it) ::kill(c.pid, SIGKILL);
      while (waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
    c.pid = -1;
    return status;
  }

  Fault fault_of(std::size_t j, int status, const Clock::time_point& start) {
    Fault f;
    f.status = RunStatus::Crashed;
    f.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    f.plugin = std::string(slot(j), strnlen(slot(j), kSlot));
    const std::string where = f.plugin.empty() ? " outside the plugins" : " while " + f.plugin + " ran";
    if (WIFSIGNALED(status)) {
      f.signal = WTERMSIG(status);
      f.message = "the run's worker process was killed by " + signal_name(f.signal) + where;
      if (f.signal == SIGKILL)
        f.message += " (by the kernel's out-of-memory killer, or another process)";
    } else {
      f.message = "the run's worker process exited (status " +
                  std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                  ") before its run was done: a plugin called exit() or _Exit()" +
                  (f.plugin.empty() ? "" : " (" + f.plugin + " was running)");
    }
    return f;
  }
};

ProcessPool::ProcessPool(int jobs, double memory_mb, double timeout_s, std::size_t tasks,
                         const std::atomic<bool>* stop, const std::atomic<bool>* abandon)
    : impl_(new Impl{std::max(1, jobs), memory_mb, timeout_s, tasks, stop, abandon, {}}) {
  impl_->children.resize(static_cast<std::size_t>(impl_->jobs));
  void* p = mmap(nullptr, impl_->children.size() * kSlot, PROT_READ | PROT_WRITE,
                 MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    delete impl_;
    throw Error(std::string("cannot map the worker processes' shared page: ") + strerror(errno));
  }
  impl_->page = static_cast<char*>(p);
}

ProcessPool::~ProcessPool() {
  for (Child& c : impl_->children)
    if (c.pid > 0) impl_->reap(c, true);
  munmap(impl_->page, impl_->children.size() * kSlot);
  delete impl_;
}

void ProcessPool::run(const Work& work, const Done& done, const Failed& failed) {
  Impl& m = *impl_;
  // A child that dies makes writes to its pipe fail (EPIPE), not this process.
  struct PipeGuard {
    void (*old)(int) = std::signal(SIGPIPE, SIG_IGN);
    ~PipeGuard() { std::signal(SIGPIPE, old); }
  } pipe_guard;
  std::size_t next = 0;
  std::string error;  // a child's work threw: the study ends after the tasks in flight
  const bool limited = m.timeout_s > 0;
  const auto limit = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(limited ? m.timeout_s : 0));
  const auto grace = std::chrono::milliseconds(100);  // between SIGUSR1 and SIGKILL
  auto stopping = [&] { return !error.empty() || (m.stop && m.stop->load()); };

  while (true) {
    // Hand out tasks to idle children (forking where none is alive).
    for (std::size_t j = 0; j < m.children.size(); ++j) {
      Child& c = m.children[j];
      while (c.task < 0 && !stopping() && next < m.tasks) {
        if (c.pid < 0) m.spawn(j, work);
        const std::uint64_t t = next;
        // Cleared before the task is sent: a child that crashes at once
        // writes its plugin's name here before this process runs again.
        std::memset(m.slot(j), 0, kSlot);
        if (!write_all(c.to, &t, sizeof t)) {  // it died while idle: a new one takes the task
          m.reap(c, true);
          continue;
        }
        c.task = static_cast<long>(next++);
        c.start = Clock::now();
        c.asked = false;
      }
    }
    std::vector<pollfd> fds;
    std::vector<std::size_t> who;
    for (std::size_t j = 0; j < m.children.size(); ++j)
      if (m.children[j].task >= 0) {
        fds.push_back({m.children[j].from, POLLIN, 0});
        who.push_back(j);
      }
    if (fds.empty()) break;  // nothing in flight, nothing more to hand out
    int wait_ms = 200;       // also how soon a Ctrl-C is seen
    if (limited) {
      const auto now = Clock::now();
      for (std::size_t j : who) {
        const Child& c = m.children[j];
        const auto due = c.asked ? c.asked_at + grace : c.start + limit;
        const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(due - now).count();
        wait_ms = static_cast<int>(std::clamp<long long>(ms + 1, 0, wait_ms));
      }
    }
    const int n = poll(fds.data(), fds.size(), wait_ms);
    if (n < 0 && errno != EINTR) throw Error(std::string("poll: ") + strerror(errno));
    if (m.abandon && m.abandon->load()) {  // a second signal: give the runs in flight up
      for (Child& c : m.children)
        if (c.pid > 0) {
          m.reap(c, true);
          c.task = -1;
        }
      break;
    }
    for (std::size_t i = 0; n > 0 && i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      const std::size_t j = who[i];
      Child& c = m.children[j];
      const std::size_t task = static_cast<std::size_t>(c.task);
      std::uint8_t kind = 0;
      std::string bytes, warning;
      if (read_all(c.from, &kind, 1) && read_str(c.from, bytes) && read_str(c.from, warning)) {
        c.task = -1;
        if (kind == kError) {
          if (error.empty()) error = bytes;
        } else {
          done(task, bytes, warning);
        }
        continue;
      }
      // No reply: the child is gone.
      const Clock::time_point start = c.start;
      const int status = m.reap(c, false);
      c.task = -1;
      failed(task, m.fault_of(j, status, start));
    }
    if (limited) {
      const auto now = Clock::now();
      for (std::size_t j = 0; j < m.children.size(); ++j) {
        Child& c = m.children[j];
        if (c.task < 0) continue;
        if (!c.asked && now >= c.start + limit) {
          ::kill(c.pid, SIGUSR1);  // which plugin is running?
          c.asked = true;
          c.asked_at = now;
        } else if (c.asked && now >= c.asked_at + grace) {
          const Clock::time_point start = c.start;
          const std::size_t task = static_cast<std::size_t>(c.task);
          m.reap(c, true);
          c.task = -1;
          Fault f;
          f.status = RunStatus::Timeout;
          f.signal = SIGKILL;
          f.seconds = std::chrono::duration<double>(now - start).count();
          f.plugin = std::string(m.slot(j), strnlen(m.slot(j), kSlot));
          char lim[32];
          std::snprintf(lim, sizeof lim, "%g", m.timeout_s);
          f.message = std::string("the run exceeded its time limit of ") + lim +
                      " s (limits.run_seconds, --run-timeout)" +
                      (f.plugin.empty() ? std::string(" outside the plugins")
                                        : " while " + f.plugin + " ran") +
                      "; its worker was killed";
          failed(task, f);
        }
      }
    }
  }
  for (Child& c : m.children)
    if (c.pid > 0) m.reap(c, false);  // closing its task pipe ends its loop
  if (!error.empty()) throw Error(error);
}

}  // namespace torsim::study_detail
