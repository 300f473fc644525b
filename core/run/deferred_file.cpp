// DeferredRunFile (torsim/run_file.hpp): a run file opened while the run
// computes.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "torsim/error.hpp"
#include "torsim/run_file.hpp"

namespace torsim {

DeferredRunFile::DeferredRunFile(std::string temporary, std::size_t hold,
                                 std::function<Opener()> load)
    : temporary_(std::move(temporary)), hold_(hold) {
  const int fd = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw Error("cannot write " + temporary_ + ": " + std::strerror(errno));
  ::close(fd);
  held_.reserve(hold_);
  started_ = std::chrono::steady_clock::now();
  loader_ = std::thread([this, load = std::move(load)] {
    try {
      opener_ = load();
    } catch (...) {
      load_error_ = std::current_exception();
    }
    loaded_at_ = std::chrono::steady_clock::now();
    loaded_.store(true, std::memory_order_release);
  });
}

DeferredRunFile::~DeferredRunFile() {
  if (loader_.joinable()) loader_.join();
  if (!file_) std::remove(temporary_.c_str());
}

void DeferredRunFile::add(double t, const Sample& s) {
  if (file_) {
    file_->add(t, s);
    return;
  }
  if (error_) return;  // reported by file()
  if (!loaded_.load(std::memory_order_acquire) && held_.size() < hold_) {
    held_.emplace_back(t, s);
    return;
  }
  try {
    open();
  } catch (...) {
    error_ = std::current_exception();
    return;
  }
  file_->add(t, s);
}

RunFileSink& DeferredRunFile::file() {
  if (error_) std::rethrow_exception(error_);
  if (!file_) open();
  return *file_;
}

double DeferredRunFile::load_ms() const {
  if (!loaded_.load(std::memory_order_acquire)) return 0;
  return std::chrono::duration<double, std::milli>(loaded_at_ - started_).count();
}

void DeferredRunFile::open() {
  if (loader_.joinable()) loader_.join();
  if (load_error_) std::rethrow_exception(load_error_);
  if (!opener_) throw Error("cannot open " + temporary_ + ": no file to open it with");
  file_ = opener_();
  if (!file_) throw Error("cannot open " + temporary_ + ": its opener returned no file");
  for (const auto& [t, s] : held_) file_->add(t, s);
}

}  // namespace torsim
