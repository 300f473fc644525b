// Strict reading of YAML mappings (internal to the core): duplicate keys,
// unknown keys, wrong types and out-of-range values are ConfigErrors naming
// the file, line (1-based), column and key path. yaml-cpp 0.7 accepts
// duplicate keys silently and never reports unknown ones: this does.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "torsim/error.hpp"
#include "torsim/params.hpp"
#include "torsim/types.hpp"

namespace torsim::detail {

inline std::string where(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.is_null() || m.line < 0) return file + " (--set)";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

inline std::string join(const std::vector<std::string>& v) {
  std::string r;
  for (std::size_t i = 0; i < v.size(); ++i) r += (i ? ", " : "") + v[i];
  return r;
}

/// Where the text being read came from: a file, and the key paths whose
/// values were set elsewhere (--set, a derived config's `set:`, a study axis),
/// with that origin. A message about such a key names its origin, not the
/// line of the file the value never appeared on.
struct Source {
  std::string file;
  std::vector<std::pair<std::string, std::string>> origins;  ///< key path → origin, in order

  /// "file:line:col: key: " or "origin: key: " for a key set elsewhere.
  std::string locate(const YAML::Node& n, const std::string& key) const {
    for (auto it = origins.rbegin(); it != origins.rend(); ++it) {
      const std::string& p = it->first;
      if (key == p || key.rfind(p + ".", 0) == 0 || key.rfind(p + "[", 0) == 0)
        return it->second + ": " + key + ": ";
    }
    return where(file, n) + ": " + (key.empty() ? std::string() : key + ": ");
  }
};

/// A YAML mapping read key by key; finish() rejects keys nobody asked for.
class MapReader {
 public:
  MapReader(const YAML::Node& n, std::string path, const std::string& file)
      : MapReader(n, std::move(path), std::make_shared<const Source>(Source{file, {}})) {}
  MapReader(const YAML::Node& n, std::string path, std::shared_ptr<const Source> src)
      : node_(n), path_(std::move(path)), src_(std::move(src)) {
    if (!n.IsMap()) fail(n, "expected a mapping");
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second)
        throw ConfigError(src_->locate(it->first, full(key)) + "duplicate key");
      keys_.push_back(key);
      nodes_.push_back(it->second);
      key_nodes_.push_back(it->first);
    }
  }

  std::string full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return src_->file; }
  /// Where `key` (of this map) was set, if an override set exactly it ("" if the file did).
  std::string origin_of(const std::string& key) const {
    const std::string k = full(key);
    for (auto it = src_->origins.rbegin(); it != src_->origins.rend(); ++it)
      if (it->first == k) return it->second;
    return "";
  }
  /// "file:line:col: key: " for node n under `key`, or the key's origin.
  std::string locate(const YAML::Node& n, const std::string& key) const {
    return src_->locate(n, key);
  }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const {
    throw ConfigError(src_->locate(n, path_) + msg);
  }
  [[noreturn]] void fail_key(const std::string& key, const std::string& msg) const {
    const YAML::Node* n = find(key);
    throw ConfigError(src_->locate(n ? *n : node_, full(key)) + msg);
  }

  bool has(const std::string& key) const { return find(key) != nullptr; }

  const YAML::Node* take(const std::string& key) {
    used_.insert(key);
    return find(key);
  }

  const YAML::Node& require(const std::string& key) {
    const YAML::Node* n = take(key);
    if (!n) throw ConfigError(src_->locate(node_, full(key)) + "required key is missing");
    return *n;
  }

  double to_real(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) throw ConfigError(src_->locate(n, full(key)) + "expected a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) throw YAML::Exception(YAML::Mark::null_mark(), "");
      return v;
    } catch (const YAML::Exception&) {
      throw ConfigError(src_->locate(n, full(key)) + "expected a number, got '" + n.Scalar() + "'");
    }
  }

  void check_range(const YAML::Node& n, const std::string& key, double v, double lo,
                   double hi) const {
    if (v < lo || v > hi) {
      std::ostringstream m;
      m << src_->locate(n, full(key)) << "value " << v << " is out of range "
        << describe_range(real_param("", "", 0, lo, hi, ""));
      throw ConfigError(m.str());
    }
  }

  double real(const std::string& key, double def, double lo = -INFINITY, double hi = INFINITY) {
    const YAML::Node* n = take(key);
    if (!n) return def;
    const double v = to_real(*n, key);
    check_range(*n, key, v, lo, hi);
    return v;
  }

  /// An integer key: a number with an integral value (2, 1e6), else an
  /// error naming the key and line (2.7 is not truncated to 2).
  long long integer(const std::string& key, long long def, long long lo, long long hi) {
    const YAML::Node* n = take(key);
    if (!n) return def;
    const double v = to_real(*n, key);
    if (v != std::floor(v) || std::abs(v) > 9007199254740992.0)
      throw ConfigError(src_->locate(*n, full(key)) + "expected an integer, got '" + n->Scalar() +
                        "'");
    check_range(*n, key, v, static_cast<double>(lo), static_cast<double>(hi));
    return static_cast<long long>(v);
  }

  template <int N>
  std::array<double, N> reals(const std::string& key, std::array<double, N> def,
                              double lo = -INFINITY, double hi = INFINITY) {
    const YAML::Node* n = take(key);
    if (!n) return def;
    return reals_of<N>(*n, key, lo, hi);
  }

  template <int N>
  std::array<double, N> reals_of(const YAML::Node& n, const std::string& key, double lo,
                                 double hi) const {
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N))
      throw ConfigError(src_->locate(n, full(key)) + "expected a list of " + std::to_string(N) +
                        " numbers");
    std::array<double, N> r{};
    for (int i = 0; i < N; ++i) {
      r[i] = to_real(n[i], key + "[" + std::to_string(i) + "]");
      check_range(n[i], key + "[" + std::to_string(i) + "]", r[i], lo, hi);
    }
    return r;
  }

  Vec3 vec3(const std::string& key, const Vec3& def) {
    auto a = reals<3>(key, {def.x(), def.y(), def.z()});
    return Vec3(a[0], a[1], a[2]);
  }

  std::string word(const std::string& key, const std::string& def,
                   const std::vector<std::string>& choices) {
    const YAML::Node* n = take(key);
    if (!n) return def;
    if (!n->IsScalar()) fail_key(key, "expected one of {" + join(choices) + "}");
    const std::string v = n->Scalar();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end())
      throw ConfigError(src_->locate(*n, full(key)) + "'" + v + "' is not one of {" +
                        join(choices) + "}");
    return v;
  }

  MapReader map(const std::string& key) {
    const YAML::Node* n = take(key);
    if (!n) return MapReader(YAML::Node(YAML::NodeType::Map), full(key), src_);
    if (!n->IsMap()) throw ConfigError(src_->locate(*n, full(key)) + "expected a mapping");
    return MapReader(*n, full(key), src_);
  }

  void finish() const {
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      if (used_.count(keys_[i])) continue;
      std::vector<std::string> known(used_.begin(), used_.end());
      throw ConfigError(src_->locate(key_nodes_[i], full(keys_[i])) + "unknown key" +
                        (known.empty() ? std::string() : " (known here: " + join(known) + ")"));
    }
  }

  /// Declares the keys this mapping may have (for the unknown-key message).
  void allow(std::initializer_list<const char*> keys) {
    for (const char* k : keys) used_.insert(k);
  }

 private:
  const YAML::Node* find(const std::string& key) const {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i] == key) return &nodes_[i];
    return nullptr;
  }

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const Source> src_;
  std::vector<std::string> keys_;
  std::vector<YAML::Node> nodes_, key_nodes_;
  std::set<std::string> used_;
};

}  // namespace torsim::detail
