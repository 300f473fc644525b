#include "torsim/video.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "torsim/error.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

/// A folder of our own under $TMPDIR, removed with the object.
class TempDir {
 public:
  explicit TempDir(const char* prefix) {
    std::string tmpl = (fs::temp_directory_path() / (std::string(prefix) + "XXXXXX")).string();
    if (mkdtemp(tmpl.data()) == nullptr)
      throw Error(std::string("cannot make a temporary folder in ") +
                  fs::temp_directory_path().string() + ": " + std::strerror(errno));
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string tail_of(const std::string& file, std::size_t lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k)
    out += "\n  " + all[k];
  return out;
}

std::vector<unsigned char> base64_decode(const std::string& in) {
  static const auto table = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int k = 0; k < 64; ++k) t[static_cast<unsigned char>(a[k])] = k;
    return t;
  }();
  std::vector<unsigned char> out;
  out.reserve(in.size() * 3 / 4);
  unsigned bits = 0;
  int n = 0;
  for (unsigned char c : in) {
    const int v = table[c];
    if (v < 0) continue;  // '=' and line breaks
    bits = (bits << 6) | static_cast<unsigned>(v);
    n += 6;
    if (n >= 8) {
      n -= 8;
      out.push_back(static_cast<unsigned char>((bits >> n) & 0xffu));
    }
  }
  return out;
}

/// Headless Chromium driven over --remote-debugging-pipe.
class Chromium {
 public:
  Chromium(const std::string& exe, int width, int height, const std::string& scratch)
      : exe_(exe), log_(scratch + "/chromium.log") {
    if (access(exe.c_str(), X_OK) != 0)
      throw Error("torsim view --video needs Chromium: " + exe +
                  " not found (Debian's chromium; cmake/install-deps.sh installs it, "
                  "TORSIM_CHROMIUM names another)");
    int to[2], from[2];
    if (pipe2(to, O_CLOEXEC) != 0 || pipe2(from, O_CLOEXEC) != 0)
      throw Error(std::string("cannot make a pipe to Chromium: ") + std::strerror(errno));
    const std::string size = "--window-size=" + std::to_string(width) + "," + std::to_string(height);
    const std::string profile = "--user-data-dir=" + scratch + "/profile";
    std::vector<std::string> args = {exe,
                                     "--headless",
                                     "--no-sandbox",
                                     "--disable-gpu",
                                     "--use-angle=swiftshader",
                                     "--enable-unsafe-swiftshader",
                                     "--remote-debugging-pipe",
                                     "--no-first-run",
                                     "--disable-extensions",
                                     "--disable-background-networking",
                                     "--disable-component-update",
                                     "--disable-sync",
                                     "--hide-scrollbars",
                                     profile,
                                     size,
                                     "about:blank"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) throw Error(std::string("cannot start Chromium: fork: ") + std::strerror(errno));
    if (pid_ == 0) {
      setpgid(0, 0);
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      // the protocol's pipe is the child's fds 3 (in) and 4 (out)
      const int in = fcntl(to[0], F_DUPFD, 10), out = fcntl(from[1], F_DUPFD, 10);
      dup2(in, 3);
      dup2(out, 4);
      const int log = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int null = ::open("/dev/null", O_RDONLY);
      if (null >= 0) dup2(null, 0);
      if (log >= 0) {
        dup2(log, 1);
        dup2(log, 2);
      }
      for (int fd = 5; fd < 1024; ++fd) close(fd);
      execv(exe_.c_str(), argv.data());
      _exit(127);
    }
    setpgid(pid_, pid_);
    close(to[0]);
    close(from[1]);
    w_ = to[1];
    r_ = from[0];
    const json targets = call("Target.getTargets", json::object());
    std::string target;
    for (const auto& t : targets["targetInfos"])
      if (t["type"] == "page") target = t["targetId"];
    if (target.empty()) fail("it shows no page");
    session_ = call("Target.attachToTarget", {{"targetId", target}, {"flatten", true}})["sessionId"];
    call("Page.enable", json::object());
    call("Runtime.enable", json::object());
    call("Emulation.setDeviceMetricsOverride",
         {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
  }
  ~Chromium() { stop(); }
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  void stop() {
    if (pid_ <= 0) return;
    if (w_ >= 0) close(w_);
    if (r_ >= 0) close(r_);
    w_ = r_ = -1;
    kill(-pid_, SIGTERM);
    for (int k = 0; k < 100; ++k) {  // 5 s, then SIGKILL
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
        kill(-pid_, SIGKILL);  // what the browser left of its group
        pid_ = -1;
        return;
      }
      usleep(50000);
    }
    kill(-pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

  void open(const std::string& url) {
    call("Page.navigate", {{"url", url}});
    wait_event("Page.loadEventFired");
  }

  json evaluate(const std::string& expression) {
    const json r = call("Runtime.evaluate", {{"expression", expression},
                                             {"awaitPromise", true},
                                             {"returnByValue", true}});
    if (r.contains("exceptionDetails"))
      throw Error("the page failed to run " + expression + ": " + r["exceptionDetails"].dump());
    return r["result"].value("value", json());
  }

  std::vector<unsigned char> screenshot() {
    return base64_decode(call("Page.captureScreenshot", {{"format", "png"}})["data"]);
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    const std::string log = tail_of(log_, 12);
    stop();
    throw Error("Chromium (" + exe_ + "): " + what +
                (log.empty() ? std::string() : "; it printed:" + log));
  }

  json read_message(double timeout) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    for (;;) {
      const std::size_t z = buf_.find('\0');
      if (z != std::string::npos) {
        json m = json::parse(buf_.substr(0, z), nullptr, false);
        buf_.erase(0, z + 1);
        if (m.is_discarded()) fail("it sent a message that is not JSON");
        return m;
      }
      const double left =
          std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0) fail("no answer in " + std::to_string(static_cast<int>(timeout)) + " s");
      pollfd p{r_, POLLIN, 0};
      const int n = poll(&p, 1, static_cast<int>(std::ceil(left * 1000)));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) continue;
      char chunk[1 << 16];
      const ssize_t got = read(r_, chunk, sizeof chunk);
      if (got <= 0) fail("it closed its debugging pipe (it exited or crashed)");
      buf_.append(chunk, static_cast<std::size_t>(got));
    }
  }

  json call(const std::string& method, const json& params, double timeout = 60) {
    json msg = {{"id", ++id_}, {"method", method}, {"params", params}};
    if (!session_.empty() && method.rfind("Target.", 0) != 0) msg["sessionId"] = session_;
    std::string text = msg.dump();
    text.push_back('\0');
    for (std::size_t off = 0; off < text.size();) {
      const ssize_t n = write(w_, text.data() + off, text.size() - off);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("cannot send it " + method);
      off += static_cast<std::size_t>(n);
    }
    for (;;) {
      json m = read_message(timeout);
      if (m.value("id", -1L) == id_) {
        if (m.contains("error")) fail(method + " failed: " + m["error"].dump());
        return m.value("result", json::object());
      }
      if (m.value("method", "") == "Runtime.exceptionThrown")
        page_errors_.push_back(m["params"]["exceptionDetails"].dump());
      events_.push_back(std::move(m));
    }
  }

  void wait_event(const std::string& method, double timeout = 60) {
    for (auto it = events_.begin(); it != events_.end(); ++it)
      if (it->value("method", "") == method) {
        events_.erase(it);
        return;
      }
    for (;;) {
      json m = read_message(timeout);
      if (m.value("method", "") == method) return;
      if (m.value("method", "") == "Runtime.exceptionThrown")
        page_errors_.push_back(m["params"]["exceptionDetails"].dump());
    }
  }

 public:
  const std::vector<std::string>& page_errors() const { return page_errors_; }

 private:
  std::string exe_, log_;
  pid_t pid_ = -1;
  int w_ = -1, r_ = -1;
  long id_ = 0;
  std::string buf_, session_;
  std::vector<json> events_;
  std::vector<std::string> page_errors_;
};

/// Runs argv to its end; its exit status, what it printed in `output`.
int run_program(const std::vector<std::string>& args, const std::string& log, std::string& output) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("cannot start ") + args[0] + ": " + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = open("/dev/null", O_RDONLY);
    if (null >= 0) dup2(null, 0);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  output = tail_of(log, 15);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

}  // namespace

VideoReport render_video(const VideoOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.width < 64 || o.height < 64 || o.width > 7680 || o.height > 4320 || o.width % 2 ||
      o.height % 2)
    throw Error("--size must be WIDTHxHEIGHT, each even and from 64 to 7680x4320 pixels, got " +
                std::to_string(o.width) + "x" + std::to_string(o.height));
  if (!o.video.empty() && fs::path(o.video).extension() != ".mp4")
    throw Error("--video " + o.video + ": give a .mp4 file (H.264)");
  const std::string ffmpeg = env_or("TORSIM_FFMPEG", "/usr/bin/ffmpeg");
  if (!o.video.empty() && access(ffmpeg.c_str(), X_OK) != 0)
    throw Error("torsim view --video needs ffmpeg: " + ffmpeg +
                " not found (Debian's ffmpeg; cmake/install-deps.sh installs it, TORSIM_FFMPEG "
                "names another)");
  std::error_code ec;
  if (!o.video.empty() && fs::is_directory(o.video, ec))
    throw Error("--video " + o.video + " is a folder: give the video's file name");
  TempDir scratch("torsim-video-");
  std::string frames = o.frames_dir;
  if (frames.empty()) {
    frames = scratch.path() + "/frames";
  } else if (fs::exists(frames, ec) && !fs::is_directory(frames, ec)) {
    throw Error("--frames " + frames + " is a file: give a folder for the frames");
  }
  fs::create_directories(frames, ec);
  if (ec) throw Error("cannot make the frames' folder " + frames + ": " + ec.message());
  // Frames of an earlier filming in the same folder would join this video.
  for (const auto& e : fs::directory_iterator(frames, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("frame_", 0) == 0 && e.path().extension() == ".png") fs::remove(e.path(), ec);
  }

  VideoReport r;
  {
    Chromium browser(env_or("TORSIM_CHROMIUM", "/usr/bin/chromium"), o.width, o.height,
                     scratch.path());
    browser.open("file://" + fs::absolute(o.page).string() + "#video");
    const json span = browser.evaluate("torsimView.video()");
    if (!span.is_object() || !span.value("webgl", false))
      throw Error("Chromium gave the page no WebGL, so there is nothing 3-D to film (" +
                  span.dump() + ")");
    const double t0 = span["t0"], t1 = span["t1"];
    // Frame k at t0 + k / fps, up to the last sample (shown by the last frame).
    long n = static_cast<long>(std::floor((t1 - t0) * o.fps + 1e-9)) + 1;
    if (t0 + (n - 1) / o.fps < t1 - 1e-9) ++n;
    for (long k = 0; k < n; ++k) {
      const double t = std::min(t0 + static_cast<double>(k) / o.fps, t1);
      char expr[96];
      std::snprintf(expr, sizeof expr, "torsimView.seek(%.17g).frame", t);
      browser.evaluate(expr);
      const std::vector<unsigned char> png = browser.screenshot();
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
      const std::string path = frames + name;
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
      out.close();
      if (!out) throw Error("cannot write the frame " + path + " (the disk may be full)");
    }
    if (!browser.page_errors().empty())
      throw Error("the page raised errors while filmed: " + browser.page_errors().front());
    r.frames = n;
  }
  r.duration = static_cast<double>(r.frames) / o.fps;

  if (!o.video.empty()) {
    const fs::path out(o.video);
    const std::string tmp = (out.parent_path() / (out.stem().string() + ".tmp.mp4")).string();
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.10g", o.fps);
    std::string printed;
    const int st = run_program({ffmpeg, "-nostdin", "-y", "-v", "error", "-framerate", rate, "-i",
                                frames + "/frame_%05d.png", "-c:v", "libx264", "-preset", "medium",
                                "-crf", "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                                tmp},
                               scratch.path() + "/ffmpeg.log", printed);
    if (st != 0) {
      fs::remove(tmp, ec);
      throw Error("ffmpeg (" + ffmpeg + ") failed with exit status " + std::to_string(st) +
                  " making " + o.video + (printed.empty() ? "" : "; it printed:" + printed));
    }
    fs::rename(tmp, out, ec);
    if (ec) {
      const std::string why = ec.message();
      fs::remove(tmp, ec);
      throw Error("cannot rename " + tmp + " to " + o.video + ": " + why);
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace torsim
