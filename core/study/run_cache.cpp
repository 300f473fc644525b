#include "run_cache.hpp"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "torsim/error.hpp"

namespace torsim::study_detail {
namespace fs = std::filesystem;
namespace {

constexpr char kMagic[8] = {'T', 'S', 'I', 'M', 'C', 'A', 'C', 'H'};

std::uint64_t fnv(const std::string& s, std::uint64_t h) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

bool slurp(const std::string& path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return static_cast<bool>(f) || f.eof();
}

}  // namespace

std::string digest(const std::string& text) {
  return hex(fnv(text, 1469598103934665603ull)) + hex(fnv(text, 0x84222325cbf29ce4ull));
}

std::string file_digest(const std::string& path) {
  std::string bytes;
  if (!slurp(path, bytes)) throw Error("cannot read " + path + " to identify it for the run cache");
  return digest(bytes);
}

RunCache::RunCache(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw Error("--cache " + dir_ + ": cannot create the cache folder: " + ec.message());
  const std::string probe = (fs::path(dir_) / (".probe-" + std::to_string(getpid()))).string();
  {
    std::ofstream f(probe, std::ios::binary);
    f << "x";
    if (!f.flush()) {
      std::remove(probe.c_str());
      throw Error("--cache " + dir_ + ": the cache folder cannot be written");
    }
  }
  std::remove(probe.c_str());
}

std::string RunCache::path(const std::string& key) const {
  return (fs::path(dir_) / key.substr(0, 2) / (key + ".run")).string();
}

std::optional<Record> RunCache::get(const std::string& key) const {
  const std::string p = path(key);
  std::string bytes;
  if (!fs::exists(p) || !slurp(p, bytes)) return std::nullopt;
  try {
    if (bytes.size() < 24 || std::memcmp(bytes.data(), kMagic, 8) != 0)
      throw Error("not a cache entry");
    const std::string body = bytes.substr(24), sum(bytes.data() + 8, 16);
    if (digest(body).substr(0, 16) != sum) throw Error("checksum mismatch");
    Record r = parse_part(body, p);
    if (r.strings["cache_key"] != key) throw Error("entry of another key");
    return r;
  } catch (const std::exception&) {
    ++damaged_;
    std::error_code ec;
    fs::remove(p, ec);  // never trusted: recomputed and written again
    return std::nullopt;
  }
}

void RunCache::put(const std::string& key, const Record& r) const {
  const std::string p = path(key);
  std::error_code ec;
  fs::create_directories(fs::path(p).parent_path(), ec);
  const std::string body = part_bytes(r);
  std::ostringstream tid;
  tid << std::this_thread::get_id();
  const std::string tmp = p + ".tmp-" + std::to_string(getpid()) + "-" + tid.str();
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(kMagic, 8);
    const std::string sum = digest(body).substr(0, 16);
    f.write(sum.data(), 16);
    f.write(body.data(), static_cast<std::streamsize>(body.size()));
    if (!f.flush()) {
      std::remove(tmp.c_str());
      throw Error("cannot write the cache entry " + tmp);
    }
  }
  fs::rename(tmp, p, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error("cannot rename " + tmp + " to " + p + ": " + ec.message());
  }
}

}  // namespace torsim::study_detail
