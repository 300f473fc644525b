// DeferredRunFile (torsim/run_file.hpp): a run file opened while the run
// computes and written on a thread beside it.
//
// The ring: the run's thread (slot, add) writes slot n % hold for sample n
// once the writer has taken sample n - hold, and publishes the samples added so
// far every kBatch samples (or when the ring is full) under mutex_; the
// writer takes the published ones in order and records how far it got
// (taken_) under mutex_. Slots [taken_, published_) belong to the writer,
// the others to the run's thread.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "torsim/error.hpp"
#include "torsim/run_file.hpp"
#include "torsim/thread_clock.hpp"

namespace torsim {
DeferredRunFile::DeferredRunFile(std::string temporary, std::size_t hold,
                                 std::function<Opener()> load)
    : temporary_(std::move(temporary)), hold_(std::max<std::size_t>(hold, 1)) {
  lock_fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd_ < 0) throw Error("cannot write " + temporary_ + ": " + std::strerror(errno));
  struct flock whole {};
  whole.l_type = F_WRLCK;
  whole.l_whence = SEEK_SET;  // l_start = l_len = 0: the whole file
  if (::fcntl(lock_fd_, F_OFD_SETLK, &whole) != 0) {
    const int e = errno;
    ::close(lock_fd_);
    if (e == EAGAIN || e == EACCES)
      throw Error(temporary_ + " is being written by another run (a live process holds its lock): "
                  "wait for it to finish, or write elsewhere (-o)");
    throw Error("cannot lock " + temporary_ + ": " + std::strerror(e));
  }
  struct stat st {};
  replaced_stale_ = ::fstat(lock_fd_, &st) == 0 && st.st_size > 0;
  if (::ftruncate(lock_fd_, 0) != 0) {
    const int e = errno;
    ::close(lock_fd_);
    throw Error("cannot write " + temporary_ + ": " + std::strerror(e));
  }
  ring_.reserve(hold_);
  slots_ = ring_.data();
  started_ = std::chrono::steady_clock::now();
  loader_ = std::thread([this, load = std::move(load)] {
    Opener opener;
    try {
      opener = load();
    } catch (...) {
      error_ = std::current_exception();
    }
    loaded_at_ = std::chrono::steady_clock::now();
    loaded_.store(true, std::memory_order_release);
    bool drop = false;
    {
      std::lock_guard<std::mutex> l(mutex_);
      drop = drop_;
    }
    if (!error_ && !drop) {  // not when destroyed meanwhile: the file would only be removed
      try {
        if (!opener) throw Error("cannot open " + temporary_ + ": no file to open it with");
        file_ = opener();
        if (!file_) throw Error("cannot open " + temporary_ + ": its opener returned no file");
      } catch (...) {
        error_ = std::current_exception();
      }
    }
    if (error_) failed_.store(true, std::memory_order_relaxed);
    held_at_open_ = added_.load(std::memory_order_relaxed);
    write();
  });
}

DeferredRunFile::~DeferredRunFile() {
  if (!stopped_) stop(true);
  if (!file_) std::remove(temporary_.c_str());  // else the file's own (gone once finished)
  ::close(lock_fd_);  // the lock with it
}

void DeferredRunFile::write() {
  const double cpu0 = thread_cpu_seconds();
  std::size_t taken = 0;
  for (;;) {
    std::size_t until = 0;
    bool drop = false;
    {
      std::unique_lock<std::mutex> l(mutex_);
      taken_ = taken;
      room_.notify_one();
      more_.wait(l, [&] { return published_ > taken || closing_; });
      if (published_ == taken) break;  // closing, every sample taken
      until = published_;
      drop = drop_;
    }
    if (drop || failed_.load(std::memory_order_relaxed)) {
      taken = until;
      continue;
    }
    try {
      for (std::size_t k = taken % hold_; taken < until; ++taken) {
        const Slot& slot = slots_[k];
        file_->add(slot.t, slot.s);
        k = k + 1 == hold_ ? 0 : k + 1;
      }
    } catch (...) {
      error_ = std::current_exception();
      failed_.store(true, std::memory_order_relaxed);
      taken = until;
    }
  }
  write_cpu_ms_ = 1e3 * (thread_cpu_seconds() - cpu0);
}

void DeferredRunFile::publish(std::size_t added) {
  {
    std::lock_guard<std::mutex> l(mutex_);
    published_ = added;
    room_seen_ = taken_;
  }
  handed_ = added;
  more_.notify_one();
}

DeferredRunFile::Slot* DeferredRunFile::next_slot() {
  if (stopped_ || failed_.load(std::memory_order_relaxed)) return nullptr;  // failure: file()
  const std::size_t n = added_.load(std::memory_order_relaxed);  // written here only
  if (n - room_seen_ == hold_) {  // the ring is full: hand it over, wait for a slot
    publish(n);
    std::unique_lock<std::mutex> l(mutex_);
    room_.wait(l, [&] { return n - taken_ < hold_ || failed_.load(std::memory_order_relaxed); });
    room_seen_ = taken_;
    if (n - room_seen_ == hold_) return nullptr;  // the file failed while the run waited
  }
  if (n < hold_ && n == ring_.size()) ring_.emplace_back();  // within the reserve: slots_ stays put
  return &slots_[cursor_];
}

void DeferredRunFile::add(double t, const Sample& s) {
  if (stopped_) {  // after file(): straight to the file, on this thread
    if (file_ && !error_) file_->add(t, s);
    return;
  }
  Slot* const next = next_slot();
  if (next == nullptr) return;  // the file failed: reported by file()
  next->t = t;
  next->s = s;
  const std::size_t n = added_.load(std::memory_order_relaxed) + 1;
  added_.store(n, std::memory_order_relaxed);
  cursor_ = cursor_ + 1 == hold_ ? 0 : cursor_ + 1;
  if (n - handed_ >= kBatch) publish(n);
}

void DeferredRunFile::stop(bool drop) {
  {
    std::lock_guard<std::mutex> l(mutex_);
    published_ = added_.load(std::memory_order_relaxed);
    closing_ = true;
    drop_ = drop;
  }
  more_.notify_one();
  loader_.join();
  stopped_ = true;
}

RunFileSink& DeferredRunFile::file() {
  if (!stopped_) stop(false);
  if (error_) std::rethrow_exception(error_);
  return *file_;
}

double DeferredRunFile::load_ms() const {
  if (!loaded_.load(std::memory_order_acquire)) return 0;
  return std::chrono::duration<double, std::milli>(loaded_at_ - started_).count();
}

}  // namespace torsim
