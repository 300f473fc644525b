#include "torsim/study.hpp"
#include "sobol.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <optional>
#include <queue>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "process_pool.hpp"
#include "run_cache.hpp"
#include "study_file.hpp"
#include "torsim/error.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/simulation.hpp"
#include "torsim/thread_clock.hpp"
#include "yaml_reader.hpp"

namespace torsim {

namespace fs = std::filesystem;
using detail::MapReader;
using detail::where;

std::uint64_t derive_seed(std::uint64_t seed, long index) {
  // splitmix64 of the study seed and the run index.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return (z ^ (z >> 31)) & ((1ull << 53) - 1);  // exactly representable as a double
}

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Flow << n;
  return e.c_str();
}

}  // namespace

namespace {

// ---------------------------------------------------------------------------
// The study spec's keys, declared once: load_study() reads them from this
// table (types, ranges, choices, defaults), study_reference_markdown() writes
// docs/study.md's reference from it, and tests/study/study_test.cpp loads a
// study with each key's example.

enum class StudyKeyType { File, Overrides, Word, Integer, Real, Section, Axes, Text, Values, Spacing, Range, Boolean };

struct StudyKey {
  const char* section;  ///< "" (top level), "limits", "axes[]" (each axis)
  const char* key;
  StudyKeyType type;
  double lo = -INFINITY, hi = INFINITY;  ///< Integer, Real, Spacing/Range values
  const char* choices = "";              ///< Word: "a|b"
  double def_number = 0;                 ///< Integer, Real
  const char* def_text = "";             ///< Word, and the docs' default of the others
  const char* unit = "";
  const char* example = "";  ///< a valid value (YAML), for the docs and the tests
  const char* needs = "";    ///< other top-level lines the example needs
  const char* doc = "";
};

const std::vector<StudyKey>& study_keys() {
  using T = StudyKeyType;
  static const std::vector<StudyKey> k = {
      {"", "base", T::File, -INFINITY, INFINITY, "", 0, "required", "", "../configs/paper.yaml", "",
       "the config every run derives from, relative to the study file"},
      {"", "set", T::Overrides, -INFINITY, INFINITY, "", 0, "{}", "", "{t_end: 0.5, contact.friction.mu: 2}", "",
       "overrides for every run: config key paths and YAML values, applied in order before the axes"},
      {"", "axes", T::Axes, -INFINITY, INFINITY, "", 0, "required", "", "", "",
       "the swept keys, each a mapping of the axis keys below; at least one"},
      {"", "combine", T::Word, -INFINITY, INFINITY, "grid|zip|sample|sobol|refine", 0, "grid", "", "zip", "",
       "grid: every combination of the axes' values (the last axis fastest); zip: the k-th value "
       "of every axis together (equal lengths); sample: `samples` points drawn in the axes' "
       "ranges; sobol: Saltelli's scheme for Sobol indices over the axes' ranges, N = `samples` "
       "rows of scrambled Sobol points, each row's runs A, B, then AB_i (A with axis i from B): "
       "N (d + 2) runs for d axes (torsim.sensitivity); refine: a boundary found round by round "
       "over 2 or 3 range axes (refine: below)"},
      {"", "samples", T::Integer, 0, 10000000, "", 0, "0", "", "4", "",
       "combine: sample: the number of points (>= 1 there); combine: sobol: the rows N (>= 2; a "
       "power of 2 keeps the Sobol points balanced)"},
      {"", "sampling", T::Word, -INFINITY, INFINITY, "uniform|latin-hypercube", 0, "latin-hypercube", "",
       "uniform", "", "combine: sample: independent uniform draws, or a Latin hypercube"},
      {"", "repeats", T::Integer, 1, 1000000, "", 1, "1", "", "2", "",
       "runs per point, each with its own seed (derived from the study seed and the run index)"},
      {"", "seed", T::Integer, 0, 9007199254740992.0, "", 1, "1", "", "7", "",
       "the study seed: the sample points and every run's seed derive from it"},
      {"", "refine", T::Section, -INFINITY, INFINITY, "", 0, "{}", "", "", "",
       "combine: refine: what decides a run's class, and the rounds"},
      {"refine", "classify", T::Text, -INFINITY, INFINITY, "", 0, "status", "", "mu_needed_max > 1",
       "combine: refine",
       "status (a run not ok is the class searched for) or METRIC > X or METRIC < X (a per-run "
       "number against a threshold; NaN counts as not)"},
      {"refine", "initial", T::Integer, 2, 1000, "", 5, "5", "", "9", "combine: refine",
       "points per axis of round 0's grid"},
      {"refine", "levels", T::Integer, 0, 12, "", 3, "3", "", "4", "combine: refine",
       "rounds after round 0, each halving the cells whose corners disagree: the resolution is "
       "(high - low) / ((initial - 1) 2^levels) per axis"},
      {"", "limits", T::Section, -INFINITY, INFINITY, "", 0, "{}", "", "", "",
       "per-run limits, enforced on the worker processes (a run past them is recorded as timeout "
       "or out_of_memory and the study goes on)"},
      {"limits", "run_seconds", T::Real, 0, 1e9, "", 3600, "3600", "s", "600", "",
       "a run's wall time (0: none)"},
      {"limits", "run_memory_mb", T::Real, 0, 1e12, "", 0, "0: available / workers", "MB", "2000", "",
       "a run's address space (0: what the process may use — its memory cgroup's limit, "
       "RLIMIT_AS, RAM, the least — divided by the workers started)"},
      {"axes[]", "key", T::Text, -INFINITY, INFINITY, "", 0, "required", "", "contact.torsion.params.k_omega", "",
       "the config key path the axis sets (any key of docs/config.md, list elements by index)"},
      {"axes[]", "values", T::Values, -INFINITY, INFINITY, "", 0, "", "", "[10, 100, 1000]", "",
       "the values, each any YAML (a number, a list, a mapping: a plugin block)"},
      {"axes[]", "linspace", T::Spacing, -INFINITY, INFINITY, "", 0, "", "", "[0.3, 0.7, 3]", "",
       "[start, stop, count]: count evenly spaced values (count a whole number >= 1)"},
      {"axes[]", "logspace", T::Spacing, -INFINITY, INFINITY, "", 0, "", "", "[1, 3, 3]", "",
       "[start, stop, count]: 10^u for count evenly spaced u"},
      {"axes[]", "range", T::Range, -INFINITY, INFINITY, "", 0, "", "", "[0.3, 0.7]", "combine: sample\nsamples: 3",
       "[low, high] (low < high): the interval combine: sample draws in"},
      {"axes[]", "log", T::Boolean, -INFINITY, INFINITY, "true|false", 0, "false", "", "true", "combine: sample\nsamples: 3",
       "with range: draw in log space (low > 0)"}};
  return k;
}

const StudyKey& study_key(const char* section, const char* key) {
  for (const StudyKey& k : study_keys())
    if (std::string(k.section) == section && std::string(k.key) == key) return k;
  throw std::logic_error(std::string("undeclared study key ") + section + "." + key);
}

std::vector<std::string> choices_of(const StudyKey& k) {
  std::vector<std::string> v;
  std::stringstream ss(k.choices);
  for (std::string w; std::getline(ss, w, '|');) v.push_back(w);
  return v;
}

std::string read_word(MapReader& m, const char* section, const char* key) {
  const StudyKey& k = study_key(section, key);
  return m.word(k.key, k.def_text, choices_of(k));
}
long read_integer(MapReader& m, const char* section, const char* key) {
  const StudyKey& k = study_key(section, key);
  return static_cast<long>(m.integer(k.key, static_cast<long long>(k.def_number),
                                     static_cast<long long>(k.lo), static_cast<long long>(k.hi)));
}
double read_real(MapReader& m, const char* section, const char* key) {
  const StudyKey& k = study_key(section, key);
  return m.real(k.key, k.def_number, k.lo, k.hi);
}

}  // namespace

std::string study_reference_markdown() {
  std::string out = "| key | type | unit | default | example | meaning |\n|---|---|---|---|---|---|\n";
  auto esc = [](std::string t) {
    for (std::size_t at = 0; (at = t.find('|', at)) != std::string::npos; at += 2) t.replace(at, 1, "\\|");
    return t;
  };
  for (const StudyKey& k : study_keys()) {
    using T = StudyKeyType;
    std::string type;
    switch (k.type) {
      case T::File: type = "file"; break;
      case T::Overrides: type = "{key.path: value}"; break;
      case T::Word: type = "one of " + esc(std::string(k.choices)); break;
      case T::Integer: type = "integer in [" + num(k.lo) + ", " + num(k.hi) + "]"; break;
      case T::Real: type = "real in [" + num(k.lo) + ", " + num(k.hi) + "]"; break;
      case T::Section: type = "mapping"; break;
      case T::Axes: type = "list of mappings"; break;
      case T::Text: type = "key path"; break;
      case T::Values: type = "non-empty list"; break;
      case T::Spacing: type = "[real, real, integer]"; break;
      case T::Range: type = "[real, real]"; break;
      case T::Boolean: type = "boolean"; break;
    }
    const std::string path = std::string(k.section).empty()   ? std::string(k.key)
                             : std::string(k.section) == "axes[]" ? "axes[]." + std::string(k.key)
                                                                  : std::string(k.section) + "." + k.key;
    out += "| `" + path + "` | " + type + " | " + k.unit + " | " + esc(k.def_text) + " | " +
           (std::string(k.example).empty() ? std::string() : "`" + esc(k.example) + "`") + " | " +
           esc(k.doc) + " |\n";
  }
  return out;
}

std::vector<StudyKeyExample> study_key_examples() {
  std::vector<StudyKeyExample> v;
  for (const StudyKey& k : study_keys())
    if (*k.example) v.push_back({k.section, k.key, k.example, k.needs});
  return v;
}

std::vector<std::string> study_plugin_path(const StudySpec& spec, const std::vector<Override>& sets) {
  std::vector<Override> fixed = spec.set;
  fixed.insert(fixed.end(), sets.begin(), sets.end());
  std::vector<std::string> dirs;
  auto add = [&](const std::vector<Override>& o) {
    for (std::string& d : config_plugin_path(spec.base, o))
      if (std::find(dirs.begin(), dirs.end(), d) == dirs.end()) dirs.push_back(std::move(d));
  };
  add(fixed);
  for (const StudyAxis& a : spec.axes)
    if (a.key == "plugin_path")
      for (const std::string& v : a.values) {
        std::vector<Override> o = fixed;
        o.push_back({a.key, v, spec.file + " (axis plugin_path)"});
        add(o);
      }
  return dirs;
}

double run_count(const StudySpec& s) {
  double runs = static_cast<double>(s.repeats);
  if (s.combine == "grid")
    for (const StudyAxis& a : s.axes) runs *= static_cast<double>(a.values.size());
  else if (s.combine == "zip")
    runs *= static_cast<double>(s.axes.empty() ? 0 : s.axes[0].values.size());
  else if (s.combine == "sobol")
    runs *= static_cast<double>(s.samples) * static_cast<double>(s.axes.size() + 2);
  else if (s.combine == "refine")  // at most the finest grid
    runs *= std::pow(static_cast<double>((s.refine.initial - 1) << s.refine.levels) + 1,
                     static_cast<double>(s.axes.size()));
  else
    runs *= static_cast<double>(s.samples);
  return runs;
}

StudySpec load_study(const std::string& file) {
  return load_study_text(read_input_file(file, "study"), file,
                         fs::path(file).parent_path().string());
}

StudySpec load_study_text(const std::string& text, const std::string& file,
                          const std::string& folder) {
  StudySpec s;
  s.file = file;
  s.text = text;
  YAML::Node root;
  try {
    root = YAML::Load(s.text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap())
    throw ConfigError(file + ": " +
                      (root.IsNull() ? std::string("the study file is empty")
                                     : "a study file is a YAML mapping, not a " +
                                           std::string(root.IsSequence() ? "list" : "scalar")) +
                      " (base:, axes: and optionally set:, combine:, ...: docs/study.md)");
  MapReader m(root, "", file);
  const YAML::Node& b = m.require("base");
  if (!b.IsScalar()) m.fail(b, "base: expected a config file name");
  fs::path base(b.Scalar());
  if (base.is_relative()) base = fs::path(folder) / base;
  s.base = base.lexically_normal().string();
  try {  // a base that cannot be read is the study's error, at its line
    (void)read_input_file(s.base, "config");
  } catch (const ConfigError& e) {
    m.fail(b, std::string("base: ") + e.what());
  }
  if (const YAML::Node* set = m.take("set")) {
    MapReader r(*set, "set", file);
    for (auto it = set->begin(); it != set->end(); ++it) {
      r.take(it->first.Scalar());
      s.set.push_back({it->first.Scalar(), emit(it->second), where(file, it->first)});
    }
  }
  s.combine = read_word(m, "", "combine");
  s.samples = read_integer(m, "", "samples");
  s.sampling = read_word(m, "", "sampling");
  s.repeats = read_integer(m, "", "repeats");
  s.seed = static_cast<std::uint64_t>(read_integer(m, "", "seed"));
  {
    MapReader r = m.map("refine");
    s.refine.classify = read_word(r, "refine", "classify");
    s.refine.initial = read_integer(r, "refine", "initial");
    s.refine.levels = read_integer(r, "refine", "levels");
    const std::string& c = s.refine.classify;
    if (c != "status") {
      static const std::regex rule(R"(\s*([A-Za-z_][A-Za-z_0-9]*)\s*([<>])\s*(\S+)\s*)");
      std::smatch mt;
      const bool matched = std::regex_match(c, mt, rule);
      const std::string number = matched ? mt[3].str() : std::string();  // strtod's end points in here
      char* end = nullptr;
      const double x = matched ? std::strtod(number.c_str(), &end) : NAN;
      if (!matched || end == nullptr || *end != '\0' || !std::isfinite(x))
        r.fail_key("classify", "expected status, or METRIC > X or METRIC < X (e.g. mu_needed_max > 1), "
                               "got '" + c + "'");
      s.refine.metric = mt[1].str();
      s.refine.above = mt[2].str() == ">";
      s.refine.threshold = x;
    }
    r.finish();
  }
  {
    MapReader l = m.map("limits");
    s.run_seconds = read_real(l, "limits", "run_seconds");
    s.run_memory_mb = read_real(l, "limits", "run_memory_mb");
    l.finish();
  }
  const YAML::Node& axes = m.require("axes");
  if (!axes.IsSequence() || axes.size() == 0) m.fail(axes, "axes: expected a list of axes");
  for (std::size_t i = 0; i < axes.size(); ++i) {
    MapReader a(axes[i], "axes." + std::to_string(i), file);
    StudyAxis ax;
    const YAML::Node& key = a.require("key");
    ax.key = key.Scalar();
    int given = 0;
    if (const YAML::Node* v = a.take("values")) {
      ++given;
      if (!v->IsSequence() || v->size() == 0) a.fail(*v, "values: expected a non-empty list");
      for (const YAML::Node& x : *v) {
        ax.values.push_back(emit(x));
        bool is_num = x.IsScalar();
        if (is_num) {
          try {
            (void)x.as<double>();
          } catch (const YAML::Exception&) {
            is_num = false;
          }
        }
        ax.numeric = ax.numeric && is_num;
      }
    }
    for (const char* kind : {"linspace", "logspace"}) {
      if (!a.has(kind)) continue;
      ++given;
      const auto r = a.reals<3>(kind, {0, 0, 0});
      // The count is checked as a double: converting one beyond long's range is undefined.
      if (!(r[2] >= 1) || r[2] != std::floor(r[2]))
        a.fail_key(kind, "expected [start, stop, count] with a whole count ≥ 1");
      if (r[2] > kMaxStudyRuns) {
        std::ostringstream msg;
        msg << "count " << std::setprecision(15) << r[2] << " is more than a study may run ("
            << static_cast<long>(kMaxStudyRuns) << ")";
        a.fail_key(kind, msg.str());
      }
      const long n = static_cast<long>(r[2]);
      for (long k = 0; k < n; ++k) {
        const double u =
            n == 1 ? r[0]
                   : r[0] + (r[1] - r[0]) * static_cast<double>(k) / static_cast<double>(n - 1);
        const double value = std::string(kind) == "logspace" ? std::pow(10.0, u) : u;
        if (!std::isfinite(value))
          a.fail_key(kind, "value " + std::to_string(k) + " is not a finite number");
        ax.values.push_back(num(value));
      }
    }
    if (a.has("range")) {
      ++given;
      const auto r = a.reals<2>("range", {0, 0});
      ax.lo = r[0];
      ax.hi = r[1];
      if (!(ax.hi > ax.lo)) a.fail_key("range", "expected [low, high] with low < high");
      if (!std::isfinite(ax.hi - ax.lo))
        a.fail_key("range", "high − low is beyond a finite number: a narrower range");
    }
    ax.log = read_word(a, "axes[]", "log") == "true";
    if (ax.log && ax.lo <= 0 && a.has("range")) a.fail_key("range", "log sampling needs low > 0");
    a.finish();
    if (given != 1) a.fail(axes[i], "give exactly one of values, linspace, logspace, range");
    const bool ranged = s.combine == "sample" || s.combine == "sobol" || s.combine == "refine";
    if (ranged && ax.values.size() > 0)
      a.fail(axes[i], "combine: " + s.combine + " takes axes with a range");
    if (!ranged && ax.values.empty())
      a.fail(axes[i], "a range axis needs combine: sample, sobol or refine");
    for (const StudyAxis& o : s.axes)  // one key, one axis: the later would silently win
      if (o.key == ax.key)
        a.fail(key, "key: " + ax.key + " is swept by an earlier axis too: one axis per key "
                    "(combine: zip pairs the values of several)");
    s.axes.push_back(ax);
  }
  if (s.combine == "zip")
    for (const StudyAxis& a : s.axes)
      if (a.values.size() != s.axes[0].values.size())
        throw ConfigError(file + ": combine: zip needs axes of equal length (" + a.key + " has " +
                          std::to_string(a.values.size()) + ", " + s.axes[0].key + " has " +
                          std::to_string(s.axes[0].values.size()) + ")");
  if (s.combine == "sample" && s.samples < 1)
    throw ConfigError(file + ": combine: sample needs samples ≥ 1");
  if (s.combine == "refine" && s.repeats != 1)
    throw ConfigError(file + ": combine: refine classifies each point once: repeats must be 1");
  if (s.combine == "refine" && (s.axes.size() < 2 || s.axes.size() > 3))
    throw ConfigError(file + ": combine: refine takes 2 or 3 axes, got " +
                      std::to_string(s.axes.size()));
  if (s.combine == "sobol") {
    if (s.samples < 2) throw ConfigError(file + ": combine: sobol needs samples ≥ 2 (the rows N)");
    if (2 * s.axes.size() > static_cast<std::size_t>(kSobolMaxDims))
      throw ConfigError(file + ": combine: sobol takes at most " +
                        std::to_string(kSobolMaxDims / 2) + " axes, got " +
                        std::to_string(s.axes.size()));
  }
  // Counted before anything is expanded: a study too large is refused with its size.
  const double runs = run_count(s);
  if (runs > kMaxStudyRuns) {
    std::ostringstream msg;
    msg << file << ": the study has " << runs << " runs, more than " << kMaxStudyRuns
        << " (one study file); split it into several studies";
    throw ConfigError(msg.str());
  }
  m.finish();
  return s;
}

std::vector<StudyRun> expand_study(const StudySpec& s, long shard_k, long shard_n) {
  std::vector<std::vector<std::string>> points;
  std::vector<std::array<long, 2>> sobol;  // (matrix, row) of each point (combine: sobol)
  const std::size_t na = s.axes.size();
  auto scaled = [&](const StudyAxis& ax, double t) {
    return ax.log ? std::exp(std::log(ax.lo) + t * (std::log(ax.hi) - std::log(ax.lo)))
                  : ax.lo + t * (ax.hi - ax.lo);
  };
  if (s.combine == "refine") {
    // Round 0's coarse grid (what the refinement starts from; its later
    // rounds depend on the results: run_refine_study).
    const long n = s.refine.initial;
    std::vector<long> idx(na, 0);
    for (bool more = true; more;) {
      std::vector<std::string> p;
      for (std::size_t a = 0; a < na; ++a)
        p.push_back(num(scaled(s.axes[a], static_cast<double>(idx[a]) / static_cast<double>(n - 1))));
      points.push_back(std::move(p));
      more = false;
      for (std::size_t a = na; a-- > 0;) {
        if (++idx[a] < n) {
          more = true;
          break;
        }
        idx[a] = 0;
      }
    }
  } else if (s.combine == "sobol") {
    // Saltelli (2010): A and B from one scrambled Sobol sequence of 2d
    // dimensions (A its first d coordinates, B the next d); row j's runs are
    // A_j, B_j, then AB_i,j = A_j with coordinate i from B_j.
    const int d = static_cast<int>(na);
    const std::vector<double> u = sobol_points(2 * d, s.samples, true, s.seed);
    for (long j = 0; j < s.samples; ++j) {
      const double* row = u.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(2 * d);
      for (long m = 0; m < d + 2; ++m) {
        std::vector<std::string> p;
        for (int i = 0; i < d; ++i) {
          const bool from_b = m == 1 || m == 2 + i;
          p.push_back(num(scaled(s.axes[static_cast<std::size_t>(i)], row[from_b ? d + i : i])));
        }
        points.push_back(std::move(p));
        sobol.push_back({m, j});
      }
    }
  } else if (s.combine == "grid") {
    std::vector<std::size_t> idx(na, 0);
    bool more = true;
    while (more) {
      std::vector<std::string> p;
      for (std::size_t a = 0; a < na; ++a) p.push_back(s.axes[a].values[idx[a]]);
      points.push_back(p);
      // Odometer: the last axis varies fastest.
      more = false;
      for (std::size_t a = na; a-- > 0;) {
        if (++idx[a] < s.axes[a].values.size()) {
          more = true;
          break;
        }
        idx[a] = 0;
      }
    }
  } else if (s.combine == "zip") {
    for (std::size_t k = 0; k < s.axes[0].values.size(); ++k) {
      std::vector<std::string> p;
      for (const StudyAxis& a : s.axes) p.push_back(a.values[k]);
      points.push_back(p);
    }
  } else {
    std::mt19937_64 gen(s.seed);
    std::uniform_real_distribution<double> u(0, 1);
    const long n = s.samples;
    std::vector<std::vector<double>> unit(na, std::vector<double>(static_cast<std::size_t>(n)));
    for (std::size_t a = 0; a < na; ++a) {
      if (s.sampling == "latin-hypercube") {
        std::vector<long> perm(static_cast<std::size_t>(n));
        for (long k = 0; k < n; ++k) perm[static_cast<std::size_t>(k)] = k;
        std::shuffle(perm.begin(), perm.end(), gen);
        for (long k = 0; k < n; ++k)
          unit[a][static_cast<std::size_t>(k)] =
              (static_cast<double>(perm[static_cast<std::size_t>(k)]) + u(gen)) /
              static_cast<double>(n);
      } else {
        for (long k = 0; k < n; ++k) unit[a][static_cast<std::size_t>(k)] = u(gen);
      }
    }
    for (long k = 0; k < n; ++k) {
      std::vector<std::string> p;
      for (std::size_t a = 0; a < na; ++a) {
        const StudyAxis& ax = s.axes[a];
        p.push_back(num(scaled(ax, unit[a][static_cast<std::size_t>(k)])));
      }
      points.push_back(p);
    }
  }
  std::vector<StudyRun> runs;
  long index = 0;
  for (std::size_t pt = 0; pt < points.size(); ++pt) {
    for (long rep = 0; rep < s.repeats; ++rep, ++index) {
      if (index % shard_n != shard_k - 1) continue;
      StudyRun r;
      r.index = index;
      r.point = static_cast<long>(pt);
      r.repeat = rep;
      if (!sobol.empty()) {
        r.sobol_matrix = sobol[pt][0];
        r.sobol_row = sobol[pt][1];
      }
      r.values = points[pt];
      r.seed = derive_seed(s.seed, index);
      r.overrides = s.set;
      for (std::size_t a = 0; a < na; ++a)
        r.overrides.push_back({s.axes[a].key, points[pt][a],
                               s.file + ": axes." + std::to_string(a) + " (" + s.axes[a].key + "=" +
                                   points[pt][a] + ")"});
      r.overrides.push_back({"seed", std::to_string(r.seed), s.file + ": derived seed"});
      runs.push_back(std::move(r));
    }
  }
  return runs;
}

namespace {

std::string run_key(const StudySpec& s, const StudyRun& r) {
  // FNV-1a over the spec text and the run's overrides.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const std::string& t) {
    for (unsigned char c : t) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;
  };
  mix(s.text);
  for (const Override& o : r.overrides) {
    mix(o.path);
    mix(o.value);
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// The study's identity: FNV-1a over the study file's text with the --set
/// lines, the base config at the end of its base: chain and the set: entries
/// of the files between, and the number of runs. The same for every shard of
/// one study; another study file, base or --set gives another.
std::string study_key(const std::string& text, const ConfigFile& base, long runs) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const std::string& t) {
    for (unsigned char c : t) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;
  };
  mix(text);
  mix(base.root_text);
  for (const Override& o : base.overrides) {
    mix(o.path);
    mix(o.value);
  }
  mix(std::to_string(runs));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// The study's text as its file records it: the spec, then the --set lines.
std::string study_text(const StudySpec& spec, const std::vector<Override>& sets) {
  std::string text = spec.text;
  if (!sets.empty()) {
    text += "\n# torsim study --set (applied to every run):\n";
    for (const Override& o : sets) text += "#   " + o.path + "=" + o.value + "\n";
  }
  return text;
}

/// What a part set's FILE.parts/study.key holds ("" when none).
std::string parts_key(const std::string& parts) {
  std::ifstream in(parts + "/study.key");
  std::string key;
  if (in) std::getline(in, key);
  return key;
}

/// The identity a part set records (FILE.parts/study.key) and checks on --resume.
void check_parts_identity(const std::string& parts, const std::string& key, const std::string& study) {
  const std::string file = parts + "/study.key";
  std::ifstream in(file);
  std::string theirs;
  if (in && std::getline(in, theirs) && theirs != key)
    throw Error(parts + " belongs to another study (study_key " + theirs + "; " + study +
                " is " + key + "): remove " + parts + " or write this study elsewhere (-o)");
  if (!in) std::ofstream(file) << key << "\n";
}

struct Finished {
  std::size_t slot = 0;  ///< row in this study (shard) file
  study_detail::Record record;
  double seconds = 0;
  bool cached = false;
  bool cache_damaged = false;  ///< the cache held a damaged entry for it (recomputed)
  std::string part;            ///< its part's bytes, as saved (a worker process sends them)
};

/// A run that did not compute: failed, or a fault the worker processes contained.
bool failed_status(const std::string& s) {
  const std::optional<RunStatus> st = run_status_named(s);
  return st && status_class(*st) == StatusClass::Fault;
}

/// The memory this process may use [MB]: the least of its memory cgroup's
/// limit (v2 memory.max of its cgroup, or v1 memory.limit_in_bytes), its
/// RLIMIT_AS and the physical RAM — under Slurm's --mem or a container the
/// cgroup, not the machine, bounds what the workers together may take.
double available_memory_mb() {
  double mb = 0;
  auto least = [&](double v) {
    if (v > 0 && std::isfinite(v)) mb = mb > 0 ? std::min(mb, v) : v;
  };
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
  if (pages > 0 && size > 0) least(static_cast<double>(pages) * static_cast<double>(size) / 1048576.0);
  struct rlimit rl {};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
    least(static_cast<double>(rl.rlim_cur) / 1048576.0);
  auto read_bytes = [](const std::string& file) -> double {
    std::ifstream in(file);
    std::string v;
    if (!(in >> v) || v == "max") return 0;
    char* end = nullptr;
    const double b = std::strtod(v.c_str(), &end);
    return end && *end == '\0' && b < 9e18 ? b / 1048576.0 : 0;  // v1's "unlimited" is ~9.2e18
  };
  std::ifstream cg("/proc/self/cgroup");
  for (std::string line; std::getline(cg, line);) {
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (controllers.empty())  // v2: the limit of this cgroup and of each above it
      for (fs::path p = fs::path("/sys/fs/cgroup") / fs::path(path).relative_path();;
           p = p.parent_path()) {
        least(read_bytes((p / "memory.max").string()));
        if (p == "/sys/fs/cgroup" || p == p.parent_path()) break;
      }
    else if ((',' + controllers + ',').find(",memory,") != std::string::npos)  // v1, likewise
      for (fs::path p = fs::path("/sys/fs/cgroup/memory") / fs::path(path).relative_path();;
           p = p.parent_path()) {
        least(read_bytes((p / "memory.limit_in_bytes").string()));
        if (p == "/sys/fs/cgroup/memory" || p == p.parent_path()) break;
      }
  }
  return mb;
}

std::string part_path(const std::string& dir, long index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run-%07ld.part", index);
  return (fs::path(dir) / buf).string();
}

/// The study's workers: --jobs, or every core.
int workers(int jobs) {
  return std::max(1, jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency()));
}

/// Each run's config, parsed on up to `jobs` threads (workers(); one per
/// 64 runs at most): each parses the resolved text with its run's overrides
/// and only reads the registry. The error thrown is the one of the first run
/// (by position in `runs`) that fails, as when they are parsed in turn: each
/// thread takes every T-th run in order and stops at its first failure, so
/// the lowest failing position is the first failure of its thread.
std::vector<RunConfig> load_run_configs(const StudySpec& spec, const std::vector<StudyRun>& runs,
                                        int jobs, const Registry& registry) {
  const std::size_t n = runs.size();
  std::vector<RunConfig> configs(n);
  if (n == 0) return configs;
  const ConfigFile base = resolve_config_file(spec.base);
  const std::size_t T = std::min(static_cast<std::size_t>(workers(jobs)), n / 64 + 1);
  std::vector<std::exception_ptr> error(T);
  std::vector<std::size_t> failed_at(T, n);
  auto load = [&](std::size_t t) {
    for (std::size_t k = t; k < n; k += T) {
      try {
        configs[k] = load_config(base, runs[k].overrides, registry);
      } catch (...) {
        error[t] = std::current_exception();
        failed_at[t] = k;
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < T; ++t) threads.emplace_back(load, t);
  load(0);
  for (std::thread& th : threads) th.join();
  const std::size_t first = static_cast<std::size_t>(
      std::min_element(failed_at.begin(), failed_at.end()) - failed_at.begin());
  if (error[first]) std::rethrow_exception(error[first]);
  return configs;
}

}  // namespace

StudyReport run_study(const StudySpec& spec, const StudyOptions& opt, const Registry& registry) {
  if (spec.combine == "refine") return run_refine_study(spec, opt, registry);
  const auto wall0 = std::chrono::steady_clock::now();
  StudyReport rep;
  // The front end's stop flag (Ctrl-C, or SIGTERM: Slurm's cancel and time
  // limit): the runs in progress finish, what is done is kept. A worker's
  // error stops the study the same way.
  std::atomic<bool> own_stop{false};
  std::atomic<bool>& stopping = opt.stop ? *opt.stop : own_stop;
  // Before it is expanded: a shard the process could not hold is refused with its size.
  // What the process may use, read once (the cgroup files): the study's size and the
  // default per-run limit both follow it.
  const double avail = available_memory_mb();
  if (avail > 0) {
    const double n = std::ceil(run_count(spec) / static_cast<double>(opt.shard_n));
    const double need = n * kStudyBytesPerRun / 1048576.0;
    if (need > 0.5 * avail)
      throw ConfigError(spec.file + ": " + num(n) + " runs" + (opt.shard_n > 1 ? " in this shard" : "") +
                        " would hold ~" + num(std::round(need)) + " MB before any runs, more than "
                        "half of the " + num(std::round(avail)) +
                        " MB this process may use: split it (--shard K/N) or sweep fewer points");
  }
  std::vector<StudyRun> mine = expand_study(spec, opt.shard_k, opt.shard_n);
  for (const Override& o : opt.sets)
    for (const StudyAxis& a : spec.axes)
      if (o.path == a.key || o.path.rfind(a.key + ".", 0) == 0 || a.key.rfind(o.path + ".", 0) == 0)
        throw ConfigError("--set " + o.path + ": the study sweeps " + a.key +
                          "; set it in the study file instead");
  const long study_runs = std::lround(run_count(spec));
  std::vector<Override> sets = opt.sets;  // named by the study file the user gave
  for (Override& o : sets)
    if (o.origin.empty()) o.origin = spec.file + " (--set " + o.path + "=" + o.value + ")";
  for (StudyRun& r : mine) r.overrides.insert(r.overrides.end(), sets.begin(), sets.end());
  rep.total = static_cast<long>(mine.size());

  // Every run's config must load before anything runs: a typo is an error now.
  // (The base file and its base: chain are read once; each run parses it with its overrides.)
  const std::vector<RunConfig> configs = load_run_configs(spec, mine, opt.jobs, registry);
  if (!configs.empty()) {
    for (const RunConfig& c : configs) {
      if (c.output_dt != configs[0].output_dt)
        throw ConfigError(spec.file + ": every run of a study needs the same output.dt");
      const RunConfig::Output &a = c.output, &b = configs[0].output;
      if (a.variables != b.variables || a.single != b.single || a.compression != b.compression ||
          a.series != b.series)
        throw ConfigError(spec.file +
                          ": every run of a study records the same output (output.variables, "
                          "precision, compression, series)");
    }
  }
  // What the study file records: by default the standard variables, float32, deflated.
  const RunConfig::Output out = configs.empty() ? RunConfig::Output{} : configs[0].output;
  const std::vector<std::string> keep = out.series ? out.variables.value_or(standard_variables())
                                                   : std::vector<std::string>{};
  // A run's record keeps the study's variables only (a run that crashed too).
  auto drop_unrecorded = [&keep](study_detail::Record& rec) {
    std::erase_if(rec.vars, [&](const RunVariable& v) {
      return std::find(keep.begin(), keep.end(), v.name) == keep.end();
    });
  };

  const std::string text = study_text(spec, opt.sets);
  const std::string key = study_key(text, resolve_config_file(spec.base), study_runs);
  const std::string shard = std::to_string(opt.shard_k) + "/" + std::to_string(opt.shard_n);
  const std::string parts = opt.output + ".parts";
  if (opt.resume && !fs::exists(parts) && fs::exists(opt.output)) {
    // Finished: nothing to resume if it is this study's (this shard's) file.
    const study_detail::StudyIdentity id = study_detail::read_identity(opt.output);
    if (id.key != key || id.shard != shard)
      throw Error(opt.output + " belongs to another study (" +
                  (id.key.empty() ? std::string("no study_key: written by an older torsim")
                                  : id.file + ", shard " + id.shard + ", study_key " + id.key) +
                  "), not to " + spec.file + " shard " + shard + " (study_key " + key +
                  "): --resume continues only the study that wrote it; remove it or write "
                  "elsewhere (-o)");
    if (opt.retry_failed)
      throw Error(opt.output + " is a finished study (no " + parts +
                  "): --retry-failed reruns the failed runs of an unfinished one; run the "
                  "failed points as a study of their own");
    rep.finished_before = true;  // nothing to resume: the study is complete
    rep.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return rep;
  }
  if (fs::exists(parts) && !opt.resume)
    throw Error(parts + " exists (an unfinished study): finish it with --resume, or remove it");
  const bool made_parts = !fs::exists(parts);
  fs::create_directories(parts);
  // A study that fails before it finished a run (a --cache it cannot open,
  // say) takes the part set it made with it: it would block the next attempt.
  struct PartsGuard {
    std::string dir;
    bool made;
    int exceptions = std::uncaught_exceptions();
    ~PartsGuard() {
      if (!made || std::uncaught_exceptions() <= exceptions) return;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().extension() == ".part") return;  // a finished run: kept for --resume
      fs::remove_all(dir, ec);
    }
  } parts_guard{parts, made_parts};
  check_parts_identity(parts, key, spec.file + " shard " + shard);

  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const std::string p = part_path(parts, mine[k].index);
    if (fs::exists(p)) {
      if (study_detail::part_key(p) != run_key(spec, mine[k]))
        throw Error(p + " belongs to another study (its spec or overrides differ): remove " +
                    parts);
      if (opt.retry_failed) {
        const std::string status = study_detail::read_part(p).strings["status"];
        if (failed_status(status)) {
          fs::remove(p);
          todo.push_back(k);
          ++rep.retried;
          continue;
        }
      }
      ++rep.skipped;
    } else {
      todo.push_back(k);
    }
  }

  // The study file is written row by row as runs finish, by this thread only
  // (HDF5); rows come from the parts of an earlier attempt, then from the workers.
  std::vector<long> indices;
  std::size_t longest = 0;  // every run has the same output.dt: the longest t_end has most samples
  for (std::size_t k = 0; k < mine.size(); ++k) {
    indices.push_back(mine[k].index);
    if (configs[k].t_end > configs[longest].t_end) longest = k;
  }
  study_detail::StudyInfo info;
  info.text = text;
  info.key = key;
  info.file = spec.file;
  info.shard_k = opt.shard_k;
  info.shard_n = opt.shard_n;
  info.total = rep.total;
  info.study_runs = study_runs;
  info.single = out.single.value_or(true);
  info.compression = out.compression.value_or(1);
  info.history = opt.history;
  for (const StudyAxis& a : spec.axes) info.axes.push_back({a.key, a.numeric});
  double h0 = thread_cpu_seconds();
  std::optional<study_detail::StudyWriter> writer;
  writer.emplace(opt.output, info, indices,
                 mine.empty() ? std::vector<double>{} : output_times(configs[longest]),
                 std::to_string(opt.shard_k) + "/" + std::to_string(opt.shard_n));
  rep.hdf5_seconds += thread_cpu_seconds() - h0;

  auto count_status = [&](const std::string& status) {
    if (status != "ok") ++rep.failed;
    if (status == to_string(RunStatus::Crashed)) ++rep.crashed;
    if (status == to_string(RunStatus::Timeout)) ++rep.timed_out;
    if (status == to_string(RunStatus::OutOfMemory)) ++rep.out_of_memory;
  };
  // The runs an earlier attempt finished: their rows from their parts, before
  // any new run (a damaged part stops the study here, with nothing changed).
  for (std::size_t k = 0; k < mine.size(); ++k) {
    if (std::find(todo.begin(), todo.end(), k) != todo.end()) continue;
    study_detail::Record rec = study_detail::read_part(part_path(parts, mine[k].index));
    h0 = thread_cpu_seconds();
    writer->add(k, rec);
    rep.hdf5_seconds += thread_cpu_seconds() - h0;
    count_status(rec.strings["status"]);  // the file's runs, resumed ones included
  }

  const int jobs = workers(opt.jobs);
  // Per-run limits (worker processes only): the study's, unless the command line says.
  const double timeout = opt.run_timeout >= 0 ? opt.run_timeout : spec.run_seconds;
  double memory_mb = opt.run_memory_mb >= 0 ? opt.run_memory_mb : spec.run_memory_mb;
  if (memory_mb == 0 && opt.isolation == StudyOptions::Isolation::Process) {
    // The workers actually started, together, within what this process may use.
    const int started = std::max<int>(1, std::min<int>(jobs, static_cast<int>(todo.size())));
    memory_mb = std::floor(avail / started);
    if (memory_mb > 0 && memory_mb < kMinRunMemoryMb)
      throw ConfigError("--jobs " + std::to_string(jobs) + " leaves " + num(memory_mb) +
                        " MB of memory per run (of " + num(avail) +
                        " MB this process may use), less than the " + num(kMinRunMemoryMb) +
                        " MB a run needs to start: fewer jobs, or --run-memory / "
                        "limits.run_memory_mb");
  }

  const std::size_t grid_len = mine.empty() ? 0 : output_sample_count(configs[longest]);

  // The run cache: one key per run of everything that decides its record.
  std::optional<study_detail::RunCache> cache;
  std::vector<std::string> cache_keys(mine.size());
  if (!opt.cache.empty()) {
    cache.emplace(opt.cache);
    std::map<std::string, std::string> file_ids;  // plugin file -> digest
    std::string recorded;
    for (const std::string& v : keep) recorded += v + " ";
    for (std::size_t k : todo) {
      // The seed is derived from the run index, which an extended study renumbers;
      // it decides nothing in a run without random choices (initial_noise = 0).
      RunConfig decides = configs[k];
      if (decides.initial_noise == 0) decides.seed = 0;
      std::string id = std::string(torsim_version()) + "\n" + to_yaml(decides) + "\nrecords " +
                       recorded + "\n";
      for (const LoadedPlugin& l : loaded_plugins(configs[k], registry)) {
        auto it = file_ids.find(l.file);
        if (it == file_ids.end())
          it = file_ids.emplace(l.file, study_detail::file_digest(l.file)).first;
        id += l.kind + " " + l.name + " " + l.version + " " + it->second + "\n";
      }
      cache_keys[k] = study_detail::digest(id);
    }
  }
  // What this study calls the run (also for a run from the cache or one that
  // crashed), its chunks, and its part.
  auto seal = [&](Finished& f) {
    const StudyRun& r = mine[f.slot];
    f.record.numbers["point"] = static_cast<double>(r.point);
    f.record.numbers["repeat"] = static_cast<double>(r.repeat);
    if (r.sobol_matrix >= 0) {
      f.record.numbers["sobol_matrix"] = static_cast<double>(r.sobol_matrix);
      f.record.numbers["sobol_row"] = static_cast<double>(r.sobol_row);
    }
    f.record.numbers["seed"] = static_cast<double>(r.seed);
    f.record.strings["run_key"] = run_key(spec, r);
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      if (spec.axes[a].numeric)
        f.record.numbers["axis:" + spec.axes[a].key] = std::stod(r.values[a]);
      else
        f.record.strings["axis:" + spec.axes[a].key] = r.values[a];
    }
    for (RunVariable& v : f.record.vars) {
      f.record.chunks[v.name] =
          study_detail::encode_chunk(v, grid_len, info.single, info.compression);
      v.data = {};  // the chunk is what the file receives
    }
    f.part = study_detail::part_bytes(f.record);
    study_detail::write_part(part_path(parts, r.index), f.part);
  };

  // One run: from the cache or computed; its record with the chunks encoded
  // (the filters run here, in parallel) and saved as its part, the durable
  // copy that --resume reads. No HDF5 here. Throws if the part is not written.
  auto compute = [&](std::size_t k, Finished& f, std::string& warning) {
    const StudyRun& r = mine[k];
    f.slot = k;
    std::optional<study_detail::Record> hit;
    if (cache) {
      const long d0 = cache->damaged();
      hit = cache->get(cache_keys[k]);
      f.cache_damaged = cache->damaged() > d0;  // (in its process; threads add up below)
    }
    if (hit) {
      // Computed before: the run's own resolved config (its seed), as a computed run records it.
      f.record = std::move(*hit);
      f.record.index = r.index;
      try {
        f.record.strings["config_yaml"] = to_yaml(build_simulation(configs[k], registry).config);
      } catch (const std::exception&) {
        f.record.strings["config_yaml"] = to_yaml(configs[k]);
      }
      f.cached = true;
    } else if (cache && opt.cache_only) {
      std::string at;
      for (std::size_t a = 0; a < spec.axes.size(); ++a)
        at += (a ? ", " : "") + spec.axes[a].key + " = " + r.values[a];
      throw Error("run " + std::to_string(r.index) + " (" + at + ") is not in the cache " +
                  opt.cache);
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      RunResult result;
      std::string config_yaml;
      try {
        Simulation sim = build_simulation(configs[k], registry);
        result = run_simulation(sim);
        config_yaml = to_yaml(sim.config);
      } catch (const std::exception& e) {
        result = RunResult{};
        result.status = dynamic_cast<const std::bad_alloc*>(&e) ||
                                dynamic_cast<const OutOfMemoryError*>(&e)
                            ? RunStatus::OutOfMemory
                            : RunStatus::Failed;
        result.status_message = e.what();
        config_yaml = to_yaml(configs[k]);
      }
      const bool out_of_memory = result.status == RunStatus::OutOfMemory;
      if (out_of_memory && memory_mb > 0)
        result.status_message += ": the run exceeded its memory limit of " + num(memory_mb) +
                                 " MB (limits.run_memory_mb, --run-memory)";
      f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::map<std::string, double> extra = study_detail::metrics(result);
      extra["run_seconds"] = f.seconds;
      f.record = study_detail::make_record(
          r.index, result, std::move(extra),
          {{"config_yaml", config_yaml}, {"plugins", plugins_json(loaded_plugins(configs[k], registry))}});
      drop_unrecorded(f.record);
      if (cache && !out_of_memory) {
        f.record.strings["cache_key"] = cache_keys[k];
        try {
          cache->put(cache_keys[k], f.record);
        } catch (const std::exception& e) {  // the study goes on without the cache entry
          warning = e.what();
        }
      }
    }
    seal(f);
  };

  long finished = 0;
  auto report = [&](bool final) {
    if (!opt.progress) return;
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    StudyProgress p;
    p.finished = finished;
    p.to_run = static_cast<long>(todo.size());
    p.done = finished + rep.skipped;
    p.total = rep.total;
    p.failed = rep.failed;
    p.eta_seconds = finished > 0 ? el / static_cast<double>(finished) *
                                       static_cast<double>(p.to_run - finished)
                                 : 0;
    p.final = final;
    opt.progress(p);
  };
  // A finished run, on this thread: its row of the study file.
  auto store = [&](Finished& f) {
    h0 = thread_cpu_seconds();
    writer->add(f.slot, f.record);
    rep.hdf5_seconds += thread_cpu_seconds() - h0;
    rep.run_seconds += f.seconds;
    if (f.cached) ++rep.cached;
    ++finished;
    ++rep.run;
    count_status(f.record.strings["status"]);
    report(false);
  };
  std::string cache_warning;

  if (opt.isolation == StudyOptions::Isolation::Thread) {
    // Worker threads in this process: no containment (a crash ends the study).
    std::atomic<std::size_t> next{0};
    std::mutex mu;
    std::condition_variable cv;
    std::queue<Finished> done;
    int running = jobs;
    std::string worker_error;
    auto worker = [&] {
      while (!stopping) {
        const std::size_t t = next++;
        if (t >= todo.size()) break;
        Finished f;
        std::string warning;
        try {
          compute(todo[t], f, warning);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (worker_error.empty()) worker_error = e.what();
          stopping = true;
          break;
        }
        std::lock_guard<std::mutex> lock(mu);
        if (!warning.empty() && cache_warning.empty()) cache_warning = warning;
        done.push(std::move(f));
        cv.notify_one();
      }
      std::lock_guard<std::mutex> lock(mu);
      --running;
      cv.notify_one();
    };
    std::vector<std::thread> pool;
    // Whatever happens on this thread, the workers are stopped and joined.
    struct Joiner {
      std::vector<std::thread>& pool;
      std::atomic<std::size_t>& next;
      std::size_t end;
      ~Joiner() {
        next = end;
        for (std::thread& t : pool)
          if (t.joinable()) t.join();
      }
    } joiner{pool, next, todo.size()};
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    while (true) {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return !done.empty() || running == 0; });
      if (done.empty() && running == 0) break;
      Finished f = std::move(done.front());
      done.pop();
      lock.unlock();
      store(f);
    }
    for (std::thread& t : pool) t.join();
    if (!worker_error.empty()) throw Error(worker_error);
  } else {
    // Worker processes: a crash, a hang or a memory blow-up costs its run only.
    study_detail::ProcessPool pool(jobs, memory_mb, timeout, todo.size(), &stopping, opt.abandon);
    pool.run(
        [&](std::size_t t, std::string& warning) {
          Finished f;
          compute(todo[t], f, warning);
          return study_detail::wire_bytes(f.part, f.seconds, f.cached, f.cache_damaged);
        },
        [&](std::size_t t, const std::string& bytes, const std::string& warning) {
          Finished f;
          f.slot = todo[t];
          f.record = study_detail::parse_wire(bytes, f.seconds, f.cached, f.cache_damaged);
          if (f.cache_damaged) ++rep.cache_damaged;
          if (!warning.empty() && cache_warning.empty()) cache_warning = warning;
          store(f);
        },
        [&](std::size_t t, const study_detail::Fault& fault) {
          // The run did not come back: its record says why, and its part keeps
          // it done for --resume (--retry-failed runs it again).
          const std::size_t k = todo[t];
          Finished f;
          f.slot = k;
          f.seconds = fault.seconds;
          RunResult result;
          result.status = RunStatus::Failed;
          result.status_message = fault.message;
          std::map<std::string, double> extra = study_detail::metrics(result);
          extra["run_seconds"] = fault.seconds;
          extra["signal"] = fault.signal;
          f.record = study_detail::make_record(
              mine[k].index, result, std::move(extra),
              {{"config_yaml", to_yaml(configs[k])},
               {"plugins", plugins_json(loaded_plugins(configs[k], registry))},
               {"fault_plugin", fault.plugin}});
          f.record.strings["status"] = to_string(fault.status);
          drop_unrecorded(f.record);  // (its series are none, but not the study's variables)
          seal(f);
          store(f);
        });
  }
  report(true);
  rep.interrupted = stopping;
  rep.signal = rep.interrupted && opt.stop_signal ? opt.stop_signal->load() : 0;
  if (cache && opt.isolation == StudyOptions::Isolation::Thread)
    rep.cache_damaged = cache->damaged();
  if (!cache_warning.empty())
    std::fprintf(stderr, "torsim study: warning: the run cache was not written: %s\n",
                 cache_warning.c_str());
  if (!rep.interrupted) {
    h0 = thread_cpu_seconds();
    writer->finish();
    rep.hdf5_seconds += thread_cpu_seconds() - h0;
    fs::remove_all(parts);
  }
  writer.reset();
  rep.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

std::vector<ShardState> study_state(const StudySpec& spec, const std::string& dir, long shards,
                                    const std::vector<Override>& sets) {
  const long all = std::lround(run_count(spec));
  const std::string key = study_key(study_text(spec, sets), resolve_config_file(spec.base), all);
  const std::string name = fs::path(spec.file).stem().string();
  if (shards > all)
    throw ConfigError("--shards " + std::to_string(shards) + ": " + spec.file + " has " +
                      std::to_string(all) + " runs, so at most " + std::to_string(all) + " shards");
  std::vector<ShardState> out;
  for (long k = 1; k <= shards; ++k) {
    ShardState st;
    st.k = k;
    st.n = shards;
    st.file = (fs::path(dir) / (shards == 1 ? name + ".h5"
                                            : name + "-shard" + std::to_string(k) + "of" +
                                                  std::to_string(shards) + ".h5"))
                  .string();
    st.runs = (all - k + shards) / shards;  // the indices i < all with i % shards == k − 1
    auto count = [&](const std::string& status) {
      const std::optional<RunStatus> s = run_status_named(status);
      if (!s) return;
      switch (status_class(*s)) {
        case StatusClass::Ok: ++st.ok; break;
        case StatusClass::Stopped: ++st.not_ok; break;
        case StatusClass::Fault: ++st.failed; break;
        case StatusClass::Missing: break;
      }
    };
    const std::string parts = st.file + ".parts";
    const std::string shard = std::to_string(k) + "/" + std::to_string(shards);
    auto foreign = [&](const std::string& theirs, const std::string& their_shard) {
      if (theirs == key && their_shard == shard) return false;
      st.other_study = (theirs.empty() ? std::string("no study_key") : "study_key " + theirs) +
                       (their_shard.empty() || their_shard == shard ? "" : ", shard " + their_shard) +
                       "; " + spec.file + (sets.empty() ? "" : " with these --set") + " is " + key;
      return true;
    };
    if (fs::is_directory(parts)) {
      if (foreign(parts_key(parts), shard)) {
        st.other_study = parts + " belongs to another study (" + st.other_study + ")";
        out.push_back(st);
        continue;
      }
      st.in_progress = true;
      for (const auto& e : fs::directory_iterator(parts))
        if (e.path().extension() == ".part")
          count(study_detail::read_part(e.path().string()).strings["status"]);
    } else if (fs::exists(st.file)) {
      const study_detail::StudyIdentity id = study_detail::read_identity(st.file);
      if (foreign(id.key, id.shard)) {
        st.other_study = st.file + " belongs to another study (" + st.other_study + ")";
        out.push_back(st);
        continue;
      }
      st.finished = true;
      for (const std::string& status : study_detail::file_statuses(st.file)) count(status);
    }
    out.push_back(st);
  }
  return out;
}

void merge_study_files(const std::vector<std::string>& inputs, const std::string& output,
                       bool partial, const std::atomic<bool>* stop) {
  study_detail::merge_studies(inputs, output, partial, stop);
}

}  // namespace torsim
