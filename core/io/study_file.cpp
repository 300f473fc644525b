#include "study_file.hpp"

#include <zlib.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>

#include "h5_util.hpp"
#include "plane_deflate.hpp"
#include "torsim/error.hpp"
#include "torsim/run_writer.hpp"

namespace torsim::study_detail {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
/// How many run status codes there are (run_record.hpp's status_names()).
int status_count() { return static_cast<int>(status_names().size()); }

/// Least-squares slope of y against x (NaN if x does not vary).
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return kNaN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double d = n * sxx - sx * sx;
  return std::abs(d) < 1e-30 ? kNaN : (n * sxy - sx * sy) / d;
}

/// Radius of the circle best fitting the points (Kåsa's algebraic fit).
double circle_radius(const std::vector<Eigen::Vector2d>& p) {
  if (p.size() < 3) return kNaN;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(p.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) << p[i].x(), p[i].y(), 1;
    b(static_cast<Eigen::Index>(i)) = -p[i].squaredNorm();
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  const double r2 = (c(0) * c(0) + c(1) * c(1)) / 4 - c(2);
  // A locus that does not move has no circle.
  double spread = 0;
  for (const auto& q : p) spread = std::max(spread, (q - p.front()).norm());
  return (r2 > 0 && spread > 1e-9) ? std::sqrt(r2) : kNaN;
}

bool is_coord(const std::string& n) {
  for (const Dimension& d : run_dimensions())
    if (n == d.name) return true;
  return false;
}

/// "2, 5-7, 9": sorted indices as ranges.
std::string ranges(const std::vector<long>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += std::to_string(v[i]) + (j > i ? "-" + std::to_string(v[j]) : "");
    i = j + 1;
  }
  return out;
}

// ---- Part files: "TSIMPRT2", then length-prefixed fields (format 1, of earlier
// torsim, held values where this one holds chunks: refused by name) ----

constexpr char kPartMagic[8] = {'T', 'S', 'I', 'M', 'P', 'R', 'T', '2'};

class Out {
 public:
  template <class T>
  void pod(const T& v) {
    buf.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    buf.append(s);
  }
  std::string buf;
};

class In {
 public:
  /// Reads `data`, which outlives this reader (`name` in messages).
  In(std::string_view data, std::string name) : d_(data), path_(std::move(name)) {}
  /// Reads a copy of its own.
  In(std::string&& data, std::string name)
      : own_(std::move(data)), d_(own_), path_(std::move(name)) {}
  In(const In&) = delete;
  In& operator=(const In&) = delete;
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string str() {
    const auto n = static_cast<std::size_t>(pod<std::uint64_t>());
    need(n);
    std::string s(d_.substr(at_, n));
    at_ += n;
    return s;
  }
  void doubles(std::vector<double>& v, std::size_t n) {
    if (n > (d_.size() - at_) / sizeof(double)) damaged();
    v.resize(n);
    if (n) std::memcpy(v.data(), d_.data() + at_, n * sizeof(double));
    at_ += n * sizeof(double);
  }
  bool done() const { return at_ == d_.size(); }
  std::size_t size() const { return d_.size(); }
  [[noreturn]] void damaged() const {
    throw Error("study part " + path_ + " is damaged: remove it and resume to rerun that run");
  }
  [[noreturn]] void damaged(const std::string& why) const {
    throw Error("study part " + path_ + " " + why);
  }

 private:
  void need(std::size_t n) const {
    if (n > d_.size() - at_) damaged();
  }
  std::string own_;
  std::string_view d_;
  std::string path_;
  std::size_t at_ = 0;
};

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read " + path);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

const std::vector<StudyNumber>& study_metrics() {
  static const std::vector<StudyNumber> m = {
      // the strain potential's drift (the paper's Section IV): per finger
      {"strain_max", "J", "max strain potential K_omega", true, true},
      {"strain_final", "J", "final strain potential K_omega", true, true},
      {"strain_norm_max", "rad", "max norm of the strain", true, true},
      {"strain_norm_final", "rad", "final norm of the strain", true, true},
      {"locus_radius", "m", "radius of the circle best fitting the contact locus (its y, z in the object frame)",
       true, true},
      {"beta", "rad", "approach angle at t = 0: the torsion axis against the face's inward normal",
       true, true},
      // the friction demand against contact.friction: per finger
      {"utilization_max", "1", "max friction utilization s", true, true},
      {"time_above_limit", "s", "time with s >= 1 - 1e-9 (the contact slips, or would)", true, true},
      {"mu_needed_max", "1", "max friction coefficient the contact needs", true, true},
      {"slip_speed_max", "m/s", "max sliding speed |A_i v|", true, true},
      {"rolling_ratio_max", "1",
       "max rolling demand |M_t|/(f a) (above 1 the in-plane moment exceeds what the patch carries)",
       true, true},
      {"mu_needed_max", "1", "max friction coefficient either contact needs", false, true},
      // what the slipping patch did (PatchTotals; zero for rolling)
      {"sliding_time", "s", "time the friction pair was on its limit surface", true, true},
      {"tilting_time", "s", "time the in-plane moment was at its bound", true, true},
      {"slide_distance", "m", "distance the patch's slider slid", true, true},
      {"spin_slip_angle", "rad", "angle the patch slipped about the normal", true, true},
      {"tilt_slip_angle", "rad", "angle the patch slipped about in-plane axes (rolled)", true, true},
      {"slips", "1", "stick-to-slide transitions of the friction pair", true, true},
      // the torsional joints' motion
      {"turns", "1", "max turns of the torsional joints from their start (mean of both)", false, true},
      {"strain_per_rev", "J", "slope of the total strain potential against the turns", false, true},
      {"strain_norm_per_rev", "rad", "slope of the strain norm against the turns", true, true},
      // the study's own record of the run
      {"run_seconds", "s", "wall time of the run in its worker", false, false},
      {"signal", "1", "the signal that ended the run's worker (0: none)", false, false},
      {"point", "1", "index of the study point", false, false},
      {"repeat", "1", "index of the repeat at the point", false, false},
      {"sobol_matrix", "1",
       "combine: sobol: the run's Saltelli matrix: 0 A, 1 B, 2 + i AB_i (A with axis i from B)",
       false, false},
      {"sobol_row", "1", "combine: sobol: the run's row j of the matrices", false, false},
      {"seed", "1", "the run's seed (derived from the study seed and the run index)", false, false}};
  return m;
}

std::optional<NumberInfo> study_number_info(const std::string& name) {
  for (const StudyNumber& n : study_metrics()) {
    if (!n.per_finger && name == n.name) return NumberInfo{n.units, n.long_name};
    if (n.per_finger)
      for (int i = 1; i <= kFingers; ++i)
        if (name == std::string(n.name) + "_" + std::to_string(i))
          return NumberInfo{n.units, std::string(n.long_name) + ", finger " + std::to_string(i)};
  }
  for (const RunNumber& n : run_numbers(RunResult{}))
    if (name == n.name) return NumberInfo{n.units, n.long_name};
  return std::nullopt;
}

std::string study_numbers_markdown() {
  std::string out = "| root attribute | type |\n|---|---|\n";
  for (const RunAttribute& a : study_attributes(StudyInfo{}, "", ""))
    out += "| `" + std::string(a.name) + "` | " +
           (a.type == RunAttribute::Type::Text      ? "text"
            : a.type == RunAttribute::Type::Integer ? "int64"
                                                    : "float64") +
           " |\n";
  out += "\n| per-run number | units | long_name |\n|---|---|---|\n";
  for (const StudyNumber& n : study_metrics())
    out += "| `" + std::string(n.name) + (n.per_finger ? "_1`, `" + std::string(n.name) + "_2" : "") +
           "` | " + n.units + " | " + n.long_name + " |\n";
  for (const RunNumber& n : run_numbers(RunResult{})) {
    std::string ln = n.long_name;  // a '|' inside a table cell is escaped
    for (std::size_t at = 0; (at = ln.find('|', at)) != std::string::npos; at += 2) ln.replace(at, 1, "\\|");
    out += "| `" + std::string(n.name) + "` | " + n.units + " | " + ln + " |\n";
  }
  return out;
}

std::vector<RunAttribute> study_attributes(const StudyInfo& info, const std::string& shard,
                                          const std::string& plugins) {
  std::vector<RunAttribute> a;
  auto text = [&](const char* name, std::string v) {
    a.push_back({name, RunAttribute::Type::Text, std::move(v), 0, 0});
  };
  auto integer = [&](const char* name, long v) {
    a.push_back({name, RunAttribute::Type::Integer, {}, 0, v});
  };
  std::string swept, kinds;
  for (const AxisInfo& x : info.axes) {
    if (!kinds.empty()) {  // one line per axis in each
      swept += '\n';
      kinds += '\n';
    }
    swept += x.key;
    kinds += x.numeric ? "numeric" : "text";
  }
  text("schema", "torsim-study/1");
  text("Conventions", "CF-1.8");
  text("title", "torsim study: " + info.file);
  text("source", torsim_version());
  text("history", info.history);
  text("references", paper_reference());
  text("output_precision", info.single ? "single" : "double");
  integer("output_compression", info.compression);
  text("study_yaml", info.text);
  text("study_file", info.file);
  text("study_key", info.key);
  text("git_commit", git_commit());
  text("plugins", plugins);
  text("swept", swept);
  text("swept_kinds", kinds);
  text("shard", shard);
  integer("total_runs", info.total);
  integer("study_runs", info.study_runs);
  return a;
}

std::map<std::string, double> metrics(const RunResult& r) {
  std::map<std::string, double> m;
  const auto& S = r.samples;
  for (int i = 0; i < kFingers; ++i) {
    const std::string f = "_" + std::to_string(i + 1);
    double kmax = S.empty() ? kNaN : 0, nmax = S.empty() ? kNaN : 0;
    std::vector<Eigen::Vector2d> locus;
    for (const Sample& s : S) {
      kmax = std::max(kmax, s.strain_energy[i]);
      nmax = std::max(nmax, s.strain_norm[i]);
      locus.push_back(s.locus[i]);
    }
    m["strain_max" + f] = kmax;
    m["strain_final" + f] = S.empty() ? kNaN : S.back().strain_energy[i];
    m["strain_norm_max" + f] = nmax;
    m["strain_norm_final" + f] = S.empty() ? kNaN : S.back().strain_norm[i];
    m["locus_radius" + f] = circle_radius(locus);
    m["beta" + f] = S.empty()
                        ? kNaN
                        : (i == 0 ? S.front().q[0](0) + S.front().q[0](1)
                                  : 3.14159265358979323846 - S.front().q[1](0) - S.front().q[1](1));
  }
  // Friction demand (docs/model.md §8): the worst utilization, how long it was
  // above 1 (the contact slips or would), the μ the run needs, the fastest slip.
  for (int i = 0; i < kFingers; ++i) {
    const std::string f = "_" + std::to_string(i + 1);
    double smax = S.empty() ? kNaN : 0, mu = smax, slip = smax, above = smax, roll = smax, last = 0;
    for (std::size_t k = 0; k < S.size(); ++k) {
      const FrictionDemand d = friction_demand(S[k], i, r.hand);
      smax = std::max(smax, d.utilization);
      mu = std::max(mu, d.mu_needed);
      roll = std::max(roll, d.rolling_ratio);
      slip = std::max(slip, S[k].slip_velocity[i].norm());
      // At the limit (s = 1 to its rounding: a slipping patch on its surface)
      // counts: the contact slips there.
      const double over = d.utilization >= 1 - 1e-9 ? 1 : 0;
      if (k > 0) above += (r.time[k] - r.time[k - 1]) * 0.5 * (over + last);
      last = over;
    }
    m["utilization_max" + f] = smax;
    m["time_above_limit" + f] = above;
    m["mu_needed_max" + f] = mu;
    m["slip_speed_max" + f] = slip;
    m["rolling_ratio_max" + f] = roll;
  }
  m["mu_needed_max"] = std::max(m["mu_needed_max_1"], m["mu_needed_max_2"]);
  for (int i = 0; i < kFingers; ++i) {
    const std::string f = "_" + std::to_string(i + 1);
    const PatchTotals& p = r.patch[static_cast<std::size_t>(i)];
    m["sliding_time" + f] = p.sliding_time;
    m["tilting_time" + f] = p.tilting_time;
    m["slide_distance" + f] = p.slide_distance;
    m["spin_slip_angle" + f] = p.spin_slip_angle;
    m["tilt_slip_angle" + f] = p.tilt_slip_angle;
    m["slips" + f] = static_cast<double>(p.slips);
  }
  // Turns of the torsional joints (mean of both) and the strain per turn.
  std::vector<double> turns, strain, n1, n2;
  double tmax = 0;
  for (const Sample& s : S) {
    const double t =
        (std::abs(s.q[0](2) - S.front().q[0](2)) + std::abs(s.q[1](2) - S.front().q[1](2))) /
        (2 * 2 * 3.14159265358979323846);
    turns.push_back(t);
    tmax = std::max(tmax, t);
    strain.push_back(s.strain_energy[0] + s.strain_energy[1]);
    n1.push_back(s.strain_norm[0]);
    n2.push_back(s.strain_norm[1]);
  }
  m["turns"] = S.empty() ? kNaN : tmax;
  m["strain_per_rev"] = slope(turns, strain);
  m["strain_norm_per_rev_1"] = slope(turns, n1);
  m["strain_norm_per_rev_2"] = slope(turns, n2);
  return m;
}

std::string encode_chunk(const RunVariable& v, std::size_t time_len, bool single, int level) {
  std::size_t row = 1;  // values per sample
  for (std::size_t k = 1; k < v.shape.size(); ++k) row *= v.shape[k];
  const std::size_t n_have = v.shape.empty() ? 0 : std::min(v.shape[0], time_len);
  const std::size_t count = time_len * row, size = single ? 4 : 8;
  std::string raw(count * size, '\0');
  for (std::size_t i = 0; i < count; ++i) {
    const double x = i < n_have * row ? v.data[i] : kNaN;
    if (single) {
      const float f = static_cast<float>(x);  // round to nearest, as HDF5's conversion
      std::memcpy(&raw[i * 4], &f, 4);
    } else {
      std::memcpy(&raw[i * 8], &x, 8);
    }
  }
  if (level <= 0) return raw;
  std::string shuffled(raw.size(), '\0');  // HDF5's shuffle: byte j of element i -> j*count + i
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t j = 0; j < size; ++j) shuffled[j * count + i] = raw[i * size + j];
  if (level == 1)  // torsim's own encoder: a block per byte plane (plane_deflate.hpp)
    return deflate_planes(reinterpret_cast<const unsigned char*>(shuffled.data()), shuffled.size(),
                          size, row);
  uLongf out_len = compressBound(static_cast<uLong>(shuffled.size()));
  std::string out(out_len, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &out_len,
                reinterpret_cast<const Bytef*>(shuffled.data()),
                static_cast<uLong>(shuffled.size()), level) != Z_OK)
    throw Error("cannot deflate the row of " + v.name);
  out.resize(out_len);
  return out;
}

Record make_record(long index, const RunResult& r, std::map<std::string, double> extra,
                   std::map<std::string, std::string> strings) {
  Record rec;
  rec.index = index;
  rec.n_time = r.samples.size();
  rec.vars = run_variables(r);
  for (const RunNumber& n : run_numbers(r)) rec.numbers[n.name] = n.value;
  for (auto& [k, v] : extra) rec.numbers[k] = v;
  rec.strings = std::move(strings);
  rec.strings["status"] = to_string(r.status);
  rec.strings["status_message"] = r.status_message;
  return rec;
}

std::string part_bytes(const Record& r) {
  Out o;
  o.buf.append(kPartMagic, sizeof kPartMagic);
  o.str(r.strings.count("run_key") ? r.strings.at("run_key") : std::string());
  o.pod<std::int64_t>(r.index);
  o.pod<std::uint64_t>(r.n_time);
  o.pod<std::uint64_t>(r.numbers.size());
  for (const auto& [k, v] : r.numbers) {
    o.str(k);
    o.pod(v);
  }
  o.pod<std::uint64_t>(r.strings.size());
  for (const auto& [k, v] : r.strings) {
    o.str(k);
    o.str(v);
  }
  o.pod<std::uint64_t>(r.vars.size());
  for (const RunVariable& v : r.vars) {
    o.str(v.name);
    o.pod<std::uint64_t>(v.dims.size());
    for (std::size_t k = 0; k < v.dims.size(); ++k) {
      o.str(v.dims[k]);
      o.pod<std::uint64_t>(v.shape[k]);
    }
    o.str(v.units);
    o.str(v.long_name);
    // A variable with its chunk is stored as the chunk only (what the study
    // file receives); its values are not needed again.
    const bool chunked = r.chunks.count(v.name) > 0;
    o.pod<std::uint8_t>(chunked ? 1 : 0);
    if (chunked) {
      o.str(r.chunks.at(v.name));
    } else {
      o.pod<std::uint64_t>(v.data.size());
      o.buf.append(reinterpret_cast<const char*>(v.data.data()), v.data.size() * sizeof(double));
    }
  }
  return std::move(o.buf);
}

void write_part(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw Error("cannot write the study part " + tmp + h5::space_hint(tmp));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

namespace {

/// The magic of a part (damaged otherwise; format 1, of torsim before the
/// chunks were saved in it, named as such).
int part_version(In& in) {
  char magic[sizeof kPartMagic];
  for (char& c : magic) c = in.pod<char>();
  if (std::memcmp(magic, kPartMagic, sizeof magic - 1) != 0) in.damaged();
  const char v = magic[sizeof magic - 1];
  if (v == '1')
    in.damaged("was written by an earlier torsim (part format 1): finish the study with that "
               "torsim, or remove the part and resume to rerun that run");
  if (v != kPartMagic[sizeof kPartMagic - 1]) in.damaged();
  return v - '0';
}

Record parse_part(In& in) {
  part_version(in);
  // Exactly what part_bytes() writes, or damaged: keys in increasing order
  // (no key twice), the header's run_key that of the strings.
  Record r;
  const std::string key = in.str();
  r.index = static_cast<long>(in.pod<std::int64_t>());
  r.n_time = static_cast<std::size_t>(in.pod<std::uint64_t>());
  for (auto n = in.pod<std::uint64_t>(); n > 0; --n) {
    std::string k = in.str();
    if (!r.numbers.empty() && !(r.numbers.rbegin()->first < k)) in.damaged();
    r.numbers.emplace_hint(r.numbers.end(), std::move(k), in.pod<double>());
  }
  for (auto n = in.pod<std::uint64_t>(); n > 0; --n) {
    std::string k = in.str();
    if (!r.strings.empty() && !(r.strings.rbegin()->first < k)) in.damaged();
    r.strings.emplace_hint(r.strings.end(), std::move(k), in.str());
  }
  if (key != (r.strings.count("run_key") ? r.strings.at("run_key") : std::string())) in.damaged();
  std::set<std::string> names;  // each variable once (its chunk is found by name)
  for (auto n = in.pod<std::uint64_t>(); n > 0; --n) {
    RunVariable v;
    v.name = in.str();
    if (!names.insert(v.name).second) in.damaged();
    std::size_t total = 1;
    for (auto d = in.pod<std::uint64_t>(); d > 0; --d) {
      v.dims.push_back(in.str());
      v.shape.push_back(static_cast<std::size_t>(in.pod<std::uint64_t>()));
      if (v.shape.back() != 0 && total > in.size() / v.shape.back()) in.damaged();  // > the file
      total *= v.shape.back();
    }
    v.units = in.str();
    v.long_name = in.str();
    const auto chunked = in.pod<std::uint8_t>();
    if (chunked > 1) in.damaged();
    if (chunked) {
      r.chunks.emplace(v.name, in.str());
    } else {
      const auto count = static_cast<std::size_t>(in.pod<std::uint64_t>());
      if (count != total) in.damaged();
      in.doubles(v.data, count);
    }
    r.vars.push_back(std::move(v));
  }
  return r;
}

}  // namespace

Record read_part(const std::string& path) {
  In in(read_file(path), path);
  Record r = parse_part(in);
  if (!in.done()) in.damaged();
  return r;
}

Record parse_part(const std::string& bytes, const std::string& name) {
  In in(std::string_view(bytes), name);
  Record r = parse_part(in);
  if (!in.done()) in.damaged();
  return r;
}

std::string wire_bytes(const std::string& part, double seconds, bool cached,
                       bool cache_damaged) {
  Out o;
  o.buf.reserve(part.size() + 9);
  o.buf.append(part);
  o.pod(seconds);
  o.pod<std::uint8_t>((cached ? 1 : 0) | (cache_damaged ? 2 : 0));
  return std::move(o.buf);
}

Record parse_wire(const std::string& bytes, double& seconds, bool& cached,
                  bool& cache_damaged) {
  constexpr std::size_t tail = sizeof(double) + 1;
  In whole(std::string_view(bytes), "(a worker's reply)");
  if (bytes.size() < tail) whole.damaged();
  In in(std::string_view(bytes).substr(0, bytes.size() - tail), "(a worker's reply)");
  Record r = parse_part(in);
  if (!in.done()) in.damaged();
  std::memcpy(&seconds, bytes.data() + bytes.size() - tail, sizeof seconds);
  const auto flags = static_cast<std::uint8_t>(bytes.back());
  if (flags > 3) whole.damaged();
  cached = (flags & 1) != 0;
  cache_damaged = (flags & 2) != 0;
  return r;
}

std::string part_key(const std::string& path) {
  std::string bytes;
  try {
    bytes = read_file(path);
  } catch (const Error&) {
    return "";
  }
  // An earlier torsim's part is an error saying so; a damaged one has no key.
  const bool earlier = bytes.size() >= sizeof kPartMagic &&
                       std::memcmp(bytes.data(), kPartMagic, sizeof kPartMagic - 1) == 0 &&
                       bytes[sizeof kPartMagic - 1] == '1';
  In in(std::move(bytes), path);
  if (earlier) part_version(in);
  try {
    part_version(in);
    return in.str();
  } catch (const Error&) {
    return "";
  }
}

struct StudyWriter::Impl {
  std::string output, tmp, shard;
  StudyInfo info;
  std::vector<long> runs;
  std::vector<double> time;
  std::string coords;
  std::unique_ptr<H5::H5File> file;
  std::map<std::string, H5::DataSet> vars;  // time-dependent, created on first use
  std::vector<bool> added;
  std::vector<std::size_t> n_time;
  std::vector<std::map<std::string, double>> numbers;
  std::vector<std::map<std::string, std::string>> strings;
  bool finished = false;

  void tag(H5::DataSet& ds) const {
    if (!coords.empty()) h5::write_string_attr(ds, "coordinates", coords);
  }

  H5::DataSet& variable(const RunVariable& v) {
    auto it = vars.find(v.name);
    if (it != vars.end()) return it->second;
    std::vector<hsize_t> shape = {runs.size(), time.size()},
                         chunk = {1, std::max<hsize_t>(1, time.size())};
    for (std::size_t k = 1; k < v.shape.size(); ++k) {
      shape.push_back(v.shape[k]);
      chunk.push_back(std::max<hsize_t>(1, v.shape[k]));
    }
    H5::DSetCreatPropList pl;
    pl.setChunk(static_cast<int>(chunk.size()), chunk.data());  // one run per chunk
    if (info.compression > 0) {
      pl.setShuffle();
      pl.setDeflate(info.compression);
    }
    pl.setFillValue(H5::PredType::NATIVE_DOUBLE, &kNaN);  // NaN where no run wrote
    pl.setAllocTime(H5D_ALLOC_TIME_INCR);
    // No chunk cache: each row is one whole chunk, written once, straight to the file.
    H5::DSetAccPropList ap;
    ap.setChunkCache(0, 0, 1.0);
    H5::DataSet ds = file->createDataSet(
        v.name, info.single ? H5::PredType::IEEE_F32LE : H5::PredType::NATIVE_DOUBLE,
        H5::DataSpace(static_cast<int>(shape.size()), shape.data()), pl, ap);
    if (!v.units.empty()) h5::write_string_attr(ds, "units", v.units);
    if (!v.long_name.empty()) h5::write_string_attr(ds, "long_name", v.long_name);
    std::vector<std::string> dims = {"run"};
    dims.insert(dims.end(), v.dims.begin(), v.dims.end());
    for (unsigned k = 0; k < dims.size(); ++k) {
      H5::DataSet scale = file->openDataSet(dims[k]);
      H5DSattach_scale(ds.getId(), scale.getId(), k);
    }
    tag(ds);
    return vars.emplace(v.name, ds).first->second;
  }

  void add(std::size_t row, const Record& r) {
    if (row >= runs.size() || added[row] || runs[row] != r.index)
      throw Error("run " + std::to_string(r.index) + " does not belong in row " +
                  std::to_string(row) + " of " + output + " (or appears twice)");
    added[row] = true;
    n_time[row] = r.n_time;
    numbers[row] = r.numbers;
    strings[row] = r.strings;
    for (const RunVariable& v : r.vars) {
      H5::DataSet& ds = variable(v);
      const std::size_t n = std::min<std::size_t>(v.shape.empty() ? 0 : v.shape[0], time.size());
      if (n == 0) continue;
      if (const auto c = r.chunks.find(v.name); c != r.chunks.end()) {
        // The worker applied the filters: the chunk goes to the file as it is.
        std::vector<hsize_t> offset(v.shape.size() + 1, 0);
        offset[0] = row;
        if (H5Dwrite_chunk(ds.getId(), H5P_DEFAULT, 0, offset.data(), c->second.size(),
                            c->second.data()) < 0)
          throw Error("cannot write the chunk of " + v.name + " for run " +
                      std::to_string(r.index) + " to " + output + h5::space_hint(output));
        continue;
      }
      H5::DataSpace fs = ds.getSpace();
      const int rank = fs.getSimpleExtentNdims();
      std::vector<hsize_t> start(static_cast<std::size_t>(rank), 0), count(start.size());
      fs.getSimpleExtentDims(count.data());
      start[0] = row;
      count[0] = 1;
      count[1] = n;
      fs.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
      H5::DataSpace ms(rank, count.data());
      ds.write(v.data.data(), H5::PredType::NATIVE_DOUBLE, ms, fs);
    }
  }

  void finish() {
    const hsize_t R = runs.size();
    for (std::size_t i = 0; i < R; ++i)
      if (!added[i] && !info.partial)
        throw Error("run " + std::to_string(runs[i]) + " is missing from " + output);
    H5::H5File& f = *file;
    // Per-run numbers: metrics, integrator statistics, swept parameters.
    std::set<std::string> numeric;
    for (const auto& m : numbers)
      for (const auto& [k, v] : m) numeric.insert(k);
    for (const std::string& k : numeric) {
      h5::Array a;
      a.dims = {"run"};
      a.shape = {R};
      for (const auto& m : numbers) a.data.push_back(m.count(k) ? m.at(k) : kNaN);
      const bool axis = k.rfind("axis:", 0) == 0;
      const std::string name = axis ? k.substr(5) : k;
      if (axis) {
        a.long_name = "swept parameter " + name;
      } else {
        const std::optional<NumberInfo> info = study_number_info(name);
        if (!info)  // every per-run number is declared (study_metrics(), run_numbers())
          throw Error("the study file has no declaration of the per-run number '" + name + "'");
        a.units = info->units;
        a.long_name = info->long_name;
      }
      H5::DataSet ds = h5::write_variable(f, name, a, false);
      if (!axis) tag(ds);
    }
    {
      h5::Array a;
      a.dims = {"run"};
      a.shape = {R};
      for (std::size_t n : n_time) a.data.push_back(static_cast<double>(n));
      a.long_name = "number of time samples the run computed";
      H5::DataSet ds = h5::write_variable(f, "n_time", a, false);
      tag(ds);
    }
    // Status as CF flags, and the strings.
    {
      std::vector<signed char> codes;
      for (const auto& m : strings)
        codes.push_back(
            static_cast<signed char>(status_code(m.count("status") ? m.at("status") : "")));
      H5::DataSet ds = f.createDataSet("status", H5::PredType::NATIVE_SCHAR, H5::DataSpace(1, &R));
      if (R) ds.write(codes.data(), H5::PredType::NATIVE_SCHAR);
      std::vector<signed char> flags(static_cast<std::size_t>(status_count()));
      std::string meanings;
      for (int i = 0; i < status_count(); ++i) {
        flags[static_cast<std::size_t>(i)] = static_cast<signed char>(i);
        meanings += std::string(i ? " " : "") + status_names()[static_cast<std::size_t>(i)];
      }
      const hsize_t n_flags = static_cast<hsize_t>(status_count());
      H5::Attribute fv = ds.createAttribute("flag_values", H5::PredType::NATIVE_SCHAR,
                                            H5::DataSpace(1, &n_flags));
      fv.write(H5::PredType::NATIVE_SCHAR, flags.data());
      h5::write_string_attr(ds, "flag_meanings", meanings);
      h5::write_string_attr(ds, "long_name", "run status");
      tag(ds);
      H5::DataSet run = f.openDataSet("run");
      H5DSattach_scale(ds.getId(), run.getId(), 0);
    }
    std::set<std::string> strkeys;
    for (const auto& m : strings)
      for (const auto& [k, v] : m) strkeys.insert(k);
    for (const std::string& k : strkeys) {
      if (k == "status" || k == "run_key" || k == "plugins" || k == "cache_key") continue;
      std::vector<std::string> vals;
      for (const auto& m : strings) vals.push_back(m.count(k) ? m.at(k) : "");
      const bool axis = k.rfind("axis:", 0) == 0;
      H5::DataSet ds = h5::write_string_variable(f, axis ? k.substr(5) : k, "run", vals);
      if (!axis) tag(ds);
    }

    H5::Group root = f.openGroup("/");
    const std::string plugins =
        strings.empty() || !strings.front().count("plugins") ? "[]" : strings.front().at("plugins");
    for (const RunAttribute& a : study_attributes(info, shard, plugins)) {
      if (a.type == RunAttribute::Type::Text)
        h5::write_string_attr(root, a.name, a.text);
      else if (a.type == RunAttribute::Type::Integer)
        h5::write_integer_attr(root, a.name, a.integer);
      else
        h5::write_number_attr(root, a.name, a.real);
    }
    f.flush(H5F_SCOPE_GLOBAL);
    vars.clear();
    file->close();
    file.reset();
    std::error_code ec;
    std::filesystem::rename(tmp, output, ec);
    if (ec) throw Error("cannot rename " + tmp + " to " + output + ": " + ec.message());
    finished = true;
  }
};

StudyWriter::StudyWriter(const std::string& output, const StudyInfo& info,
                         std::vector<long> run_indices, std::vector<double> time, std::string shard)
    : impl_(std::make_unique<Impl>()) {
  H5::Exception::dontPrint();
  Impl& w = *impl_;
  w.output = output_target(output);
  w.tmp = w.output + ".tmp";
  w.shard = std::move(shard);
  w.info = info;
  w.runs = std::move(run_indices);
  w.time = std::move(time);
  for (std::size_t i = 1; i < w.runs.size(); ++i)
    if (w.runs[i] <= w.runs[i - 1])
      throw Error("run " + std::to_string(w.runs[i]) + " appears twice in the study inputs");
  for (const AxisInfo& a : info.axes) w.coords += (w.coords.empty() ? "" : " ") + a.key;
  w.added.assign(w.runs.size(), false);
  w.n_time.assign(w.runs.size(), 0);
  w.numbers.resize(w.runs.size());
  w.strings.resize(w.runs.size());
  try {
    w.file = std::make_unique<H5::H5File>(w.tmp, H5F_ACC_TRUNC);
    std::vector<double> run_idx(w.runs.begin(), w.runs.end());
    h5::write_scale(*w.file, "run", run_idx, "1", "run index in the study", true);
    for (const Dimension& d : run_dimensions()) {
      if (!d.size)
        h5::write_scale(*w.file, d.name, w.time, d.units, d.long_name);
      else if (d.units)
        h5::write_scale(*w.file, d.name, d.values, d.units, d.long_name, d.integer());
      else
        h5::write_label_scale(*w.file, d.name, std::vector<std::string>(d.labels.begin(), d.labels.end()), d.long_name);
    }
  } catch (const H5::Exception& e) {
    const std::string why = "cannot write the study file " + w.tmp + ": HDF5: " +
                            e.getDetailMsg() + h5::space_hint(w.tmp);
    try {  // nothing half-made is left (the destructor does not run for a constructor that throws)
      if (w.file) w.file->close();
    } catch (const H5::Exception&) {
      (void)w.file.release();  // (a close that failed must not be tried again by ~H5File)
    }
    std::remove(w.tmp.c_str());
    throw Error(why);
  }
}

StudyWriter::~StudyWriter() {
  if (impl_->finished) return;
  try {
    impl_->vars.clear();
    if (impl_->file) impl_->file->close();
  } catch (const H5::Exception&) {
    // A close that failed (a full disk) must not be tried again: ~H5File
    // would close the half-released file a second time and crash. The C++
    // handle is abandoned; the caller reports the error and leaves.
    (void)impl_->file.release();
  }
  std::remove(impl_->tmp.c_str());
}

void StudyWriter::add(std::size_t row, const Record& r) {
  try {
    impl_->add(row, r);
  } catch (const H5::Exception& e) {
    throw Error("cannot write run " + std::to_string(r.index) + " to " + impl_->tmp +
                ": HDF5: " + e.getDetailMsg());
  }
}

void StudyWriter::finish() {
  try {
    impl_->finish();
  } catch (const H5::Exception& e) {
    throw Error("cannot write the study file " + impl_->tmp + ": HDF5: " + e.getDetailMsg() + h5::space_hint(impl_->tmp));
  }
}

std::vector<std::string> file_statuses(const std::string& path) {
  H5::Exception::dontPrint();
  try {
    H5::H5File f(path, H5F_ACC_RDONLY);
    if (h5::string_attr(f.openGroup("/"), "schema") != "torsim-study/1")
      throw Error(path + " is not a torsim-study/1 file");
    const std::size_t n = h5::read_array(f, "run").data.size();
    std::vector<signed char> codes(n);
    if (n) f.openDataSet("status").read(codes.data(), H5::PredType::NATIVE_SCHAR);
    std::vector<std::string> out;
    for (signed char c : codes) {
      if (c < 0 || c >= status_count())
        throw Error(path + ": status code " + std::to_string(c) + " is not one of 0.." +
                    std::to_string(status_count() - 1));
      out.push_back(status_names()[static_cast<std::size_t>(c)]);
    }
    return out;
  } catch (const H5::Exception& e) {
    throw Error("cannot read " + path + ": HDF5: " + e.getDetailMsg());
  }
}

StudyIdentity read_identity(const std::string& path) {
  H5::Exception::dontPrint();
  try {
    if (!H5::H5File::isHdf5(path)) throw Error(path + " is not an HDF5 file, so not a study file");
    H5::H5File f(path, H5F_ACC_RDONLY);
    H5::Group root = f.openGroup("/");
    std::map<std::string, double> nums;
    std::map<std::string, std::string> strs;
    h5::root_attrs(f, nums, strs);
    if (strs["schema"] != "torsim-study/1")
      throw Error(path + " is not a study file (schema '" + strs["schema"] + "', not torsim-study/1)");
    return {strs["study_key"], strs["shard"], strs["study_file"], strs["git_commit"],
            strs["study_yaml"]};
  } catch (const H5::Exception& e) {
    throw Error("cannot read the study file " + path + " (damaged or truncated?): HDF5: " +
                e.getDetailMsg());
  }
}

void merge_studies(const std::vector<std::string>& inputs, const std::string& output,
                   bool partial, const std::atomic<bool>* stop) {
  H5::Exception::dontPrint();
  for (const std::string& in : inputs)
    if (!std::filesystem::is_regular_file(in))
      throw Error("merge: no study file " + in + " (a shard not run yet, or not finished?)");
  try {
    // First pass: the study, and every input's run indices and time grid.
    StudyInfo info;
    std::vector<double> longest;
    std::vector<long> index;
    std::map<long, std::string> owner;  // run index -> the input holding it
    std::string commit;
    long shard_n = 0;
    for (std::size_t n = 0; n < inputs.size(); ++n) {
      (void)read_identity(inputs[n]);  // an input that is no study file, or damaged, is named
      H5::H5File f(inputs[n], H5F_ACC_RDONLY);
      H5::Group root = f.openGroup("/");
      if (h5::string_attr(root, "schema") != "torsim-study/1")
        throw Error(inputs[n] + " is not a torsim-study/1 file");
      const std::string text = h5::string_attr(root, "study_yaml");
      const std::string built = h5::string_attr(root, "git_commit");
      std::map<std::string, double> nums;
      std::map<std::string, std::string> strs;
      h5::root_attrs(f, nums, strs);
      if (!nums.count("study_runs"))
        throw Error(inputs[n] + " has no study_runs attribute (written by an older torsim): "
                                "rerun its shard");
      const long runs_here = static_cast<long>(nums["study_runs"]);
      long k = 0, nn = 0;
      if (std::sscanf(h5::string_attr(root, "shard").c_str(), "%ld/%ld", &k, &nn) == 2 && nn > 0)
        shard_n = shard_n == 0 || shard_n == nn ? nn : -1;  // -1: inputs of different splits
      if (n == 0) {
        info.text = text;
        info.file = h5::string_attr(root, "study_file");
        std::stringstream sw(h5::string_attr(root, "swept")),
            sk(h5::string_attr(root, "swept_kinds"));
        std::string key, kind;
        while (std::getline(sw, key) && std::getline(sk, kind))
          info.axes.push_back({key, kind == "numeric"});
        info.study_runs = runs_here;
        commit = built;
        info.single = strs.count("output_precision") && strs["output_precision"] == "single";
        info.compression =
            nums.count("output_compression") ? static_cast<int>(nums["output_compression"]) : 0;
        info.history = h5::string_attr(root, "history");
        info.key = strs["study_key"];
      } else if (text != info.text) {
        throw Error(inputs[n] + " comes from another study than " + inputs[0] +
                    " (study_yaml differs)");
      } else if (strs["study_key"] != info.key) {
        throw Error(inputs[n] + " comes from another study than " + inputs[0] +
                    " (study_key " + strs["study_key"] + " against " + info.key +
                    ": the same study file over another base config or --set)");
      } else if (built != commit) {
        throw Error(inputs[n] + " was written by torsim " + built + ", " + inputs[0] +
                    " by torsim " + commit + ": rerun the shards with one build");
      } else if (runs_here != info.study_runs) {
        throw Error(inputs[n] + " counts " + std::to_string(runs_here) + " runs in the study, " +
                    inputs[0] + " " + std::to_string(info.study_runs));
      }
      const std::vector<double> status_runs = h5::read_array(f, "run").data;
      std::vector<signed char> codes(status_runs.size());
      if (!codes.empty()) f.openDataSet("status").read(codes.data(), H5::PredType::NATIVE_SCHAR);
      for (std::size_t i = 0; i < status_runs.size(); ++i) {
        const long r = static_cast<long>(status_runs[i]);
        if (r < 0 || r >= info.study_runs || static_cast<double>(r) != status_runs[i])
          throw Error(inputs[n] + ": run index " + std::to_string(status_runs[i]) +
                      " is outside the study's 0.." + std::to_string(info.study_runs - 1));
        if (codes[i] < 0 || codes[i] >= status_count())
          throw Error(inputs[n] + ": run " + std::to_string(r) + " has status code " +
                      std::to_string(codes[i]) + ", not one of 0.." +
                      std::to_string(status_count() - 1));
        if (codes[i] == 4) continue;  // a missing row of a partial merge: not a run
        if (const auto it = owner.find(r); it != owner.end())
          throw Error("run " + std::to_string(r) + " is in both " + it->second + " and " +
                      inputs[n]);
        owner[r] = inputs[n];
        index.push_back(r);
      }
      const std::vector<double> time = h5::read_array(f, "time").data;
      if (time.size() > longest.size()) longest = time;
    }
    std::vector<long> missing;
    for (long r = 0; r < info.study_runs; ++r)
      if (!owner.count(r)) missing.push_back(r);
    if (!missing.empty() && !partial) {
      std::ostringstream m;
      m << "the inputs hold " << owner.size() << " of the study's " << info.study_runs
        << " runs; missing: " << ranges(missing);
      if (shard_n > 0) {
        std::map<long, std::vector<long>> by_shard;
        for (long r : missing) by_shard[r % shard_n + 1].push_back(r);
        m << " (";
        bool first = true;
        for (const auto& [k, v] : by_shard) {
          m << (first ? "" : "; ") << "shard " << k << "/" << shard_n << ": " << v.size()
            << " run" << (v.size() == 1 ? "" : "s");
          first = false;
        }
        m << ")";
      }
      m << ". Finish them (torsim study --resume, or rerun those shards), or merge with "
           "--partial to write a study whose missing runs have status 'missing'";
      throw Error(m.str());
    }
    info.total = info.study_runs;
    info.partial = !missing.empty();
    index.insert(index.end(), missing.begin(), missing.end());
    std::sort(index.begin(), index.end());
    StudyWriter w(output, info, index, longest, "merged");
    auto row_of = [&](long run) {
      return static_cast<std::size_t>(std::lower_bound(index.begin(), index.end(), run) -
                                      index.begin());
    };
    // Second pass: one input in memory at a time, its rows written as read.
    for (std::size_t n = 0; n < inputs.size(); ++n) {
      if (stop != nullptr && stop->load())  // SIGINT/SIGTERM: OUT.tmp is removed on the way out
        throw Error("interrupted; nothing written to " + output);
      H5::H5File f(inputs[n], H5F_ACC_RDONLY);
      H5::Group root = f.openGroup("/");
      const std::vector<double> runs = h5::read_array(f, "run").data;
      const std::vector<double> ntime = h5::read_array(f, "n_time").data;
      std::vector<Record> here(runs.size());
      for (std::size_t i = 0; i < runs.size(); ++i) {
        here[i].index = static_cast<long>(runs[i]);
        here[i].n_time = static_cast<std::size_t>(ntime[i]);
        here[i].strings["plugins"] = h5::string_attr(root, "plugins");
      }
      std::vector<signed char> codes(runs.size());
      if (!runs.empty()) f.openDataSet("status").read(codes.data(), H5::PredType::NATIVE_SCHAR);
      for (std::size_t i = 0; i < runs.size(); ++i)
        here[i].strings["status"] = codes[i] == 4 ? "" : status_names()[static_cast<std::size_t>(codes[i])];  // checked above
      for (const std::string& name : h5::datasets(f)) {
        if (is_coord(name) || name == "run" || name == "n_time" || name == "status") continue;
        H5::DataSet ds = f.openDataSet(name);
        const std::vector<std::string> dims = h5::dim_names(ds);
        bool axis = false;
        for (const AxisInfo& a : info.axes) axis = axis || a.key == name;
        const std::string key = axis ? "axis:" + name : name;
        if (ds.getTypeClass() == H5T_STRING) {
          const std::vector<std::string> v = h5::read_strings(f, name);
          for (std::size_t i = 0; i < runs.size(); ++i) here[i].strings[key] = v[i];
          continue;
        }
        h5::Array a = h5::read_array(f, name);
        if (dims.size() == 1) {
          for (std::size_t i = 0; i < runs.size(); ++i) here[i].numbers[key] = a.data[i];
          continue;
        }
        std::size_t row = 1;
        for (std::size_t k = 2; k < a.shape.size(); ++k) row *= a.shape[k];
        for (std::size_t i = 0; i < runs.size(); ++i) {
          RunVariable v;
          v.name = name;
          v.dims.assign(a.dims.begin() + 1, a.dims.end());
          v.shape.assign(a.shape.begin() + 1, a.shape.end());
          v.shape[0] = static_cast<std::size_t>(ntime[i]);
          v.units = a.units;
          v.long_name = a.long_name;
          const auto start = a.data.begin() + static_cast<long>(i * a.shape[1] * row);
          v.data.assign(start, start + static_cast<long>(v.shape[0] * row));
          here[i].vars.push_back(std::move(v));
        }
      }
      for (std::size_t i = 0; i < here.size(); ++i)
        if (codes[i] != 4) w.add(row_of(here[i].index), here[i]);
    }
    w.finish();
  } catch (const H5::Exception& e) {
    throw Error("cannot merge into " + output + ": HDF5: " + e.getDetailMsg());
  }
}

}  // namespace torsim::study_detail
