#include "study_file.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "h5_util.hpp"
#include "torsim/error.hpp"
#include "torsim/run_writer.hpp"

namespace torsim::study_detail {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kCoords[] = {"time", "finger", "joint", "xyz", "quat", "dir"};
const char* const kStatus[] = {"ok", "contact_lost", "diverged", "failed"};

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

struct Record {
  long index = 0;
  std::vector<double> time;
  std::map<std::string, h5::Array> vars;  // time-dependent
  std::map<std::string, double> numbers;  // per-run numbers (axis:<key> for numeric axes)
  std::map<std::string, std::string> strings;
};

bool is_coord(const std::string& n) {
  for (const char* c : kCoords)
    if (n == c) return true;
  return false;
}

int status_code(const std::string& s) {
  for (int i = 0; i < 4; ++i)
    if (s == kStatus[i]) return i;
  return 3;
}

Record read_part(const std::string& path, const StudyInfo& info) {
  H5::H5File f(path, H5F_ACC_RDONLY);
  Record r;
  std::map<std::string, double> nums;
  std::map<std::string, std::string> strs;
  h5::root_attrs(f, nums, strs);
  decode_extra(strs["extra"], nums, strs);
  r.index = static_cast<long>(nums.at("run_index"));
  r.time = h5::read_array(f, "time").data;
  for (const std::string& n : h5::datasets(f))
    if (!is_coord(n)) r.vars[n] = h5::read_array(f, n);
  for (const auto& [k, v] : nums)
    if (k != "run_index") r.numbers[k] = v;
  for (const char* k : {"status", "status_message", "config_yaml", "plugins", "run_key"})
    r.strings[k] = strs[k];
  for (std::size_t a = 0; a < info.axes.size(); ++a) {
    const std::string v = strs["axis_" + std::to_string(a)];
    if (info.axes[a].numeric)
      r.numbers["axis:" + info.axes[a].key] = std::stod(v);
    else
      r.strings["axis:" + info.axes[a].key] = v;
  }
  return r;
}

void write_study(const std::string& output, std::vector<Record>& recs, const StudyInfo& info,
                 const std::string& shard) {
  std::sort(recs.begin(), recs.end(),
            [](const Record& a, const Record& b) { return a.index < b.index; });
  for (std::size_t i = 1; i < recs.size(); ++i)
    if (recs[i].index == recs[i - 1].index)
      throw Error("run " + std::to_string(recs[i].index) + " appears twice in the study inputs");
  const hsize_t R = recs.size();
  std::vector<double> time;
  for (const Record& r : recs)
    if (r.time.size() > time.size()) time = r.time;
  const hsize_t T = time.size();

  const std::string tmp = output + ".tmp";
  {
    H5::H5File f(tmp, H5F_ACC_TRUNC);
    std::vector<double> run_idx;
    for (const Record& r : recs) run_idx.push_back(static_cast<double>(r.index));
    h5::write_scale(f, "run", run_idx, "1", "run index in the study");
    h5::write_scale(f, "time", time, "s", "time");
    h5::write_scale(f, "finger", {1, 2}, "1", "finger index i");
    h5::write_scale(f, "joint", {1, 2, 3}, "1", "joint index j (3: torsional fingertip joint)");
    h5::write_label_scale(f, "xyz", {"x", "y", "z"}, "inertial axis");
    h5::write_label_scale(f, "quat", {"w", "x", "y", "z"}, "quaternion component");
    h5::write_label_scale(f, "dir", {"Y", "Z"}, "object-frame tangent direction");

    std::string coords;
    for (const AxisInfo& a : info.axes) coords += (coords.empty() ? "" : " ") + a.key;
    auto tag = [&](H5::DataSet& ds) {
      if (!coords.empty()) h5::write_string_attr(ds, "coordinates", coords);
    };

    // Time-dependent variables, NaN after a run stops.
    std::vector<std::string> names;
    for (const Record& r : recs)
      for (const auto& [n, a] : r.vars)
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    for (const std::string& n : names) {
      const h5::Array* proto = nullptr;
      for (const Record& r : recs)
        if (r.vars.count(n) && !r.vars.at(n).shape.empty()) proto = &r.vars.at(n);
      if (!proto) continue;
      h5::Array a;
      a.dims = {"run"};
      a.dims.insert(a.dims.end(), proto->dims.begin(), proto->dims.end());
      a.shape = {R, T};
      std::size_t row = 1;
      for (std::size_t k = 1; k < proto->shape.size(); ++k) {
        a.shape.push_back(proto->shape[k]);
        row *= proto->shape[k];
      }
      a.units = proto->units;
      a.long_name = proto->long_name;
      a.data.assign(R * T * row, kNaN);
      for (std::size_t i = 0; i < recs.size(); ++i) {
        auto it = recs[i].vars.find(n);
        if (it == recs[i].vars.end()) continue;
        std::copy(it->second.data.begin(), it->second.data.end(),
                  a.data.begin() + static_cast<long>(i * T * row));
      }
      H5::DataSet ds = h5::write_variable(f, n, a, false);
      tag(ds);
    }

    // Per-run numbers: metrics, integrator statistics, swept parameters.
    std::set<std::string> numeric;
    for (const Record& r : recs)
      for (const auto& [k, v] : r.numbers) numeric.insert(k);
    for (const std::string& k : numeric) {
      h5::Array a;
      a.dims = {"run"};
      a.shape = {R};
      for (const Record& r : recs) a.data.push_back(r.numbers.count(k) ? r.numbers.at(k) : kNaN);
      const bool axis = k.rfind("axis:", 0) == 0;
      const std::string name = axis ? k.substr(5) : k;
      a.long_name = axis ? "swept parameter " + name : name;
      H5::DataSet ds = h5::write_variable(f, name, a, false);
      if (!axis) tag(ds);
    }
    {
      h5::Array a;
      a.dims = {"run"};
      a.shape = {R};
      for (const Record& r : recs) a.data.push_back(static_cast<double>(r.time.size()));
      a.long_name = "number of time samples the run computed";
      H5::DataSet ds = h5::write_variable(f, "n_time", a, false);
      tag(ds);
    }
    // Status as CF flags, and the strings.
    {
      std::vector<signed char> codes;
      for (const Record& r : recs)
        codes.push_back(static_cast<signed char>(status_code(r.strings.at("status"))));
      H5::DataSet ds = f.createDataSet("status", H5::PredType::NATIVE_SCHAR, H5::DataSpace(1, &R));
      if (R) ds.write(codes.data(), H5::PredType::NATIVE_SCHAR);
      const signed char flags[4] = {0, 1, 2, 3};
      const hsize_t four = 4;
      H5::Attribute fv =
          ds.createAttribute("flag_values", H5::PredType::NATIVE_SCHAR, H5::DataSpace(1, &four));
      fv.write(H5::PredType::NATIVE_SCHAR, flags);
      h5::write_string_attr(ds, "flag_meanings", "ok contact_lost diverged failed");
      h5::write_string_attr(ds, "long_name", "run status");
      tag(ds);
      H5::DataSet run = f.openDataSet("run");
      H5DSattach_scale(ds.getId(), run.getId(), 0);
    }
    std::set<std::string> strkeys;
    for (const Record& r : recs)
      for (const auto& [k, v] : r.strings) strkeys.insert(k);
    for (const std::string& k : strkeys) {
      if (k == "status" || k == "run_key" || k == "plugins") continue;
      std::vector<std::string> vals;
      for (const Record& r : recs) vals.push_back(r.strings.count(k) ? r.strings.at(k) : "");
      const bool axis = k.rfind("axis:", 0) == 0;
      H5::DataSet ds = h5::write_string_variable(f, axis ? k.substr(5) : k, "run", vals);
      if (!axis) tag(ds);
    }

    H5::Group root = f.openGroup("/");
    h5::write_string_attr(root, "schema", "torsim-study/1");
    h5::write_string_attr(root, "study_yaml", info.text);
    h5::write_string_attr(root, "study_file", info.file);
    h5::write_string_attr(root, "git_commit", git_commit());
    h5::write_string_attr(root, "plugins", recs.empty() ? "[]" : recs.front().strings["plugins"]);
    std::string swept, kinds;
    for (const AxisInfo& a : info.axes) {
      swept += (swept.empty() ? "" : "\n") + a.key;
      kinds += (kinds.empty() ? "" : "\n") + std::string(a.numeric ? "numeric" : "text");
    }
    h5::write_string_attr(root, "swept", swept);
    h5::write_string_attr(root, "swept_kinds", kinds);
    h5::write_string_attr(root, "shard", shard);
    h5::write_number_attr(root, "total_runs", static_cast<double>(info.total));
    f.flush(H5F_SCOPE_GLOBAL);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, output, ec);
  if (ec) throw Error("cannot rename " + tmp + " to " + output + ": " + ec.message());
}

}  // namespace

std::map<std::string, double> metrics(const RunResult& r) {
  std::map<std::string, double> m;
  const auto& S = r.samples;
  for (int i = 0; i < 2; ++i) {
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

std::string part_key(const std::string& part) {
  H5::Exception::dontPrint();
  try {
    H5::H5File f(part, H5F_ACC_RDONLY);
    H5::Group g = f.openGroup("/");
    std::map<std::string, double> n;
    std::map<std::string, std::string> s;
    decode_extra(h5::string_attr(g, "extra"), n, s);
    return s["run_key"];
  } catch (const H5::Exception&) {
    return "";
  }
}

void write_study_from_parts(const std::string& output, const std::vector<std::string>& parts,
                            const StudyInfo& info) {
  H5::Exception::dontPrint();
  try {
    std::vector<Record> recs;
    for (const std::string& p : parts) recs.push_back(read_part(p, info));
    write_study(output, recs, info,
                std::to_string(info.shard_k) + "/" + std::to_string(info.shard_n));
  } catch (const H5::Exception& e) {
    throw Error("cannot write the study file " + output + ": HDF5: " + e.getDetailMsg());
  }
}

void merge_studies(const std::vector<std::string>& inputs, const std::string& output) {
  H5::Exception::dontPrint();
  try {
    std::vector<Record> recs;
    StudyInfo info;
    for (std::size_t n = 0; n < inputs.size(); ++n) {
      H5::H5File f(inputs[n], H5F_ACC_RDONLY);
      H5::Group root = f.openGroup("/");
      if (h5::string_attr(root, "schema") != "torsim-study/1")
        throw Error(inputs[n] + " is not a torsim-study/1 file");
      const std::string text = h5::string_attr(root, "study_yaml");
      if (n == 0) {
        info.text = text;
        info.file = h5::string_attr(root, "study_file");
        std::stringstream sw(h5::string_attr(root, "swept")),
            sk(h5::string_attr(root, "swept_kinds"));
        std::string k, kind;
        while (std::getline(sw, k) && std::getline(sk, kind))
          info.axes.push_back({k, kind == "numeric"});
        std::map<std::string, double> nums;
        std::map<std::string, std::string> strs;
        h5::root_attrs(f, nums, strs);
        info.total = static_cast<long>(nums["total_runs"]);
      } else if (text != info.text) {
        throw Error(inputs[n] + " comes from another study than " + inputs[0] +
                    " (study_yaml differs)");
      }
      const std::vector<double> runs = h5::read_array(f, "run").data;
      const std::vector<double> time = h5::read_array(f, "time").data;
      const std::vector<double> ntime = h5::read_array(f, "n_time").data;
      std::vector<Record> here(runs.size());
      for (std::size_t i = 0; i < runs.size(); ++i) {
        here[i].index = static_cast<long>(runs[i]);
        here[i].time.assign(time.begin(), time.begin() + static_cast<long>(ntime[i]));
        here[i].strings["plugins"] = h5::string_attr(root, "plugins");
      }
      std::vector<signed char> codes(runs.size());
      if (!runs.empty()) f.openDataSet("status").read(codes.data(), H5::PredType::NATIVE_SCHAR);
      for (std::size_t i = 0; i < runs.size(); ++i) here[i].strings["status"] = kStatus[codes[i]];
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
          h5::Array v;
          v.dims.assign(a.dims.begin() + 1, a.dims.end());
          v.shape.assign(a.shape.begin() + 1, a.shape.end());
          v.shape[0] = static_cast<hsize_t>(ntime[i]);
          v.units = a.units;
          v.long_name = a.long_name;
          const auto start = a.data.begin() + static_cast<long>(i * a.shape[1] * row);
          v.data.assign(start, start + static_cast<long>(v.shape[0] * row));
          here[i].vars[name] = std::move(v);
        }
      }
      for (Record& r : here) recs.push_back(std::move(r));
    }
    write_study(output, recs, info, "merged");
  } catch (const H5::Exception& e) {
    throw Error("cannot merge into " + output + ": HDF5: " + e.getDetailMsg());
  }
}

}  // namespace torsim::study_detail
