#include "torsim/run_writer.hpp"

#include <H5Cpp.h>
#include <hdf5_hl.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <algorithm>
#include <map>

#include <nlohmann/json.hpp>

#include "h5_util.hpp"
#include "run_record.hpp"
#include "torsim/error.hpp"

namespace torsim {
namespace {

struct Dim {
  const char* name;
  hsize_t size;
};

class Writer {
 public:
  Writer(const std::string& path, bool single = false, int compression = 0)
      : file_(path, H5F_ACC_TRUNC, creation()),
        single_(single),
        compression_(compression) {}

  /// The root group keeps up to 256 attributes in compact storage: HDF5's
  /// default (8) moves them to dense storage, which makes a write ~8x slower.
  static H5::FileCreatPropList creation() {
    H5::FileCreatPropList p;
    H5Pset_attr_phase_change(p.getId(), 256, 200);
    return p;
  }

  void coord_numeric(const char* name, const std::vector<double>& v, const char* units,
                     const char* long_name) {
    const hsize_t n = v.size();
    H5::DataSpace sp(1, &n);
    H5::DataSet ds = file_.createDataSet(name, H5::PredType::NATIVE_DOUBLE, sp);
    if (n) ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
    attr(ds, "units", units);
    attr(ds, "long_name", long_name);
    H5DSset_scale(ds.getId(), name);
    scales_[name] = ds;
  }

  void coord_labels(const char* name, const std::vector<const char*>& labels,
                    const char* long_name) {
    const hsize_t n = labels.size();
    H5::DataSpace sp(1, &n);
    H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
    st.setCset(H5T_CSET_UTF8);
    H5::DataSet ds = file_.createDataSet(name, st, sp);
    // A small conversion buffer: HDF5's default (1 MB, calloc'ed for every
    // variable-length write) made this the most expensive call of a write.
    H5::DSetMemXferPropList xfer;
    xfer.setBuffer(64 * 1024, nullptr, nullptr);
    ds.write(labels.data(), st, H5::DataSpace::ALL, H5::DataSpace::ALL, xfer);
    attr(ds, "long_name", long_name);
    H5DSset_scale(ds.getId(), name);
    scales_[name] = ds;
  }

  /// A double variable over named dimensions (each already a coordinate here).
  void variable(const RunVariable& v) {
    std::vector<hsize_t> shape(v.shape.begin(), v.shape.end());
    H5::DataSpace sp(static_cast<int>(shape.size()), shape.data());
    H5::DSetCreatPropList pl;
    if (compression_ > 0 && !v.data.empty()) {
      std::vector<hsize_t> chunk = shape;
      chunk[0] = std::min<hsize_t>(shape[0], 4096);  // time blocks
      pl.setChunk(static_cast<int>(chunk.size()), chunk.data());
      pl.setShuffle();
      pl.setDeflate(compression_);
    }
    H5::DataSet ds = file_.createDataSet(
        v.name, single_ ? H5::PredType::IEEE_F32LE : H5::PredType::NATIVE_DOUBLE, sp, pl);
    if (!v.data.empty()) ds.write(v.data.data(), H5::PredType::NATIVE_DOUBLE);
    attr(ds, "units", v.units);
    attr(ds, "long_name", v.long_name);
    std::string names;
    for (const std::string& d : v.dims) {
      if (!names.empty()) names.push_back(' ');
      names.append(d);
    }
    attr(ds, "dimensions", names);  // also readable without the scales
    for (unsigned k = 0; k < v.dims.size(); ++k)
      H5DSattach_scale(ds.getId(), scales_.at(v.dims[k]).getId(), k);
  }

  template <class Obj>
  static void attr(Obj& o, const char* key, const std::string& value) {
    H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
    st.setCset(H5T_CSET_UTF8);
    H5::Attribute a = o.createAttribute(key, st, H5::DataSpace(H5S_SCALAR));
    const char* c = value.c_str();
    a.write(st, &c);
  }
  void root_attr(const char* key, const std::string& value) {
    H5::Group g = file_.openGroup("/");
    attr(g, key, value);
  }
  void root_attr(const char* key, double value) {
    H5::Group g = file_.openGroup("/");
    H5::Attribute a =
        g.createAttribute(key, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_DOUBLE, &value);
  }
  void root_attr(const char* key, long value) {
    H5::Group g = file_.openGroup("/");
    const long long v = value;
    H5::Attribute a = g.createAttribute(key, H5::PredType::NATIVE_LLONG, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_LLONG, &v);
  }
  void flush() { file_.flush(H5F_SCOPE_GLOBAL); }
  void close() {
    scales_.clear();
    file_.close();
  }

 private:
  H5::H5File file_;
  bool single_;
  int compression_;
  std::map<std::string, H5::DataSet> scales_;
};

}  // namespace

std::string plugins_json(const std::vector<LoadedPlugin>& p) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const LoadedPlugin& l : p)
    j.push_back({{"name", l.name}, {"kind", l.kind}, {"version", l.version}, {"file", l.file}});
  return j.dump();
}

const char* torsim_version() {
  static const std::string v = std::string("torsim ") + TORSIM_VERSION_STRING + " (git " +
                               git_commit() + ")";
  return v.c_str();
}

const char* paper_reference() {
  return "Tahara, Maruta & Yamamoto, External Sensorless Dynamic Object Manipulation by a Dual "
         "Soft-Fingered Robotic Hand with Torsional Fingertip Motion";
}

std::vector<std::string> run_variable_names() {
  std::vector<std::string> n;
  for (const RunVariable& v : run_variables(RunResult{})) n.push_back(v.name);
  return n;
}

const std::vector<std::string>& standard_variables() {
  static const std::vector<std::string> s = {
      "q",           "object_position", "object_quaternion", "virtual_position",
      "virtual_attitude", "normal_force", "strain_potential", "strain_norm",
      "contact_locus", "rolling_force", "tangential_force", "friction_utilization",
      "energy",      "dissipated"};
  return s;
}

std::vector<RunVariable> run_variables(const RunResult& r) {
  std::vector<RunVariable> out;
  const auto& S = r.samples;
  auto size_of = [&](const std::string& d) { return dimension_size(d, S.size()); };
  auto var = [&](const char* name, std::vector<std::string> dims, const char* units,
                 const char* long_name, const std::function<double(std::size_t)>& fill) {
    RunVariable v;
    v.name = name;
    v.units = units;
    v.long_name = long_name;
    std::size_t total = 1;
    for (const std::string& d : dims) {
      v.shape.push_back(size_of(d));
      total *= v.shape.back();
    }
    v.dims = std::move(dims);
    v.data.resize(total);
    for (std::size_t i = 0; i < total; ++i) v.data[i] = fill(i);
    out.push_back(std::move(v));
  };
  auto per_finger_joint = [&](const char* name, const char* units, const char* ln, auto get) {
    var(name, {"time", "finger", "joint"}, units, ln, [&](std::size_t i) {
      return get(S[i / 6], static_cast<int>((i / 3) % 2))(static_cast<int>(i % 3));
    });
  };
  per_finger_joint("q", "rad", "joint angle", [](const Sample& s, int f) { return s.q[f]; });
  per_finger_joint("qdot", "rad/s", "joint velocity",
                   [](const Sample& s, int f) { return s.qd[f]; });
  per_finger_joint("u", "N m", "joint torque", [](const Sample& s, int f) { return s.u[f]; });
  var("tip_position", {"time", "finger", "xyz"}, "m", "fingertip centre x_0i",
      [&](std::size_t i) { return S[i / 6].tip[(i / 3) % 2](static_cast<int>(i % 3)); });
  auto vec3 = [&](const char* name, const char* units, const char* ln, auto get) {
    var(name, {"time", "xyz"}, units, ln,
        [&](std::size_t i) { return get(S[i / 3])(static_cast<int>(i % 3)); });
  };
  vec3("object_position", "m", "object centre of mass x", [](const Sample& s) { return s.x; });
  vec3("object_velocity", "m/s", "object velocity", [](const Sample& s) { return s.xd; });
  vec3("object_omega", "rad/s", "object angular velocity (inertial frame)",
       [](const Sample& s) { return s.w; });
  var("object_quaternion", {"time", "quat"}, "1", "object attitude (w, x, y, z)",
      [&](std::size_t i) { return S[i / 4].quat(static_cast<int>(i % 4)); });
  vec3("virtual_position", "m", "virtual object position x~ (Eq. 14)",
       [](const Sample& s) { return s.virtual_position; });
  var("virtual_attitude", {"time"}, "rad", "virtual object attitude theta~ (Eq. 14)",
      [&](std::size_t i) { return S[i].virtual_attitude; });
  vec3("setpoint_position", "m", "desired virtual position x_d",
       [](const Sample& s) { return s.setpoint.position; });
  var("setpoint_attitude", {"time"}, "rad", "desired virtual attitude theta_d",
      [&](std::size_t i) { return S[i].setpoint.attitude; });
  var("setpoint_torsion", {"time", "finger"}, "rad", "desired torsion angle q_i3d",
      [&](std::size_t i) { return S[i / 2].setpoint.torsion[i % 2]; });
  var("setpoint_grasp_force", {"time"}, "N", "desired grasping force f_d",
      [&](std::size_t i) { return S[i].setpoint.grasp_force; });
  auto per_finger = [&](const char* name, const char* units, const char* ln, auto get) {
    var(name, {"time", "finger"}, units, ln, [&](std::size_t i) { return get(S[i / 2])[i % 2]; });
  };
  per_finger("penetration", "m", "fingertip penetration Delta r_i (Eq. 7)",
             [](const Sample& s) { return s.penetration; });
  per_finger("normal_force", "N", "grasping force f_i (Eq. 8)",
             [](const Sample& s) { return s.normal_force; });
  per_finger("strain_potential", "J", "torsional strain potential K_omega_i (Eq. 9)",
             [](const Sample& s) { return s.strain_energy; });
  per_finger("strain_norm", "rad", "torsion model state norm |Omega_obj - Omega_qi|",
             [](const Sample& s) { return s.strain_norm; });
  var("rolling_force", {"time", "finger", "dir"}, "N",
      "rolling constraint force lambda_Yi, lambda_Zi",
      [&](std::size_t i) { return S[i / 4].lambda(static_cast<int>(i % 4)); });
  auto per_finger_dir = [&](const char* name, const char* units, const char* ln, auto get) {
    var(name, {"time", "finger", "dir"}, units, ln, [&](std::size_t i) {
      return get(S[i / 4])[(i / 2) % 2](static_cast<int>(i % 2));
    });
  };
  per_finger_dir("tangential_force", "N",
                 "tangential contact force F_t,i along (Y, Z) (lambda_i for rolling)",
                 [](const Sample& s) { return s.tangential_force; });
  per_finger_dir("slip_velocity", "m/s",
                 "relative sliding velocity of the contact points A_i v along (Y, Z)",
                 [](const Sample& s) { return s.slip_velocity; });
  per_finger("spin_moment", "N m", "spin moment r_X . tau_i of the torsion model on the object",
             [](const Sample& s) { return s.spin_moment; });
  per_finger("spin_slip_rate", "rad/s", "spin slip rate sigma_i of the patch (0 for rolling)",
             [](const Sample& s) { return s.spin_slip; });
  // Derived once per sample and finger, then read by the five variables.
  std::vector<FrictionDemand> fd(2 * S.size());
  for (std::size_t i = 0; i < fd.size(); ++i)
    fd[i] = friction_demand(S[i / 2], static_cast<int>(i % 2), r.hand);
  auto demand = [&](const char* name, const char* units, const char* ln, double FrictionDemand::*m) {
    var(name, {"time", "finger"}, units, ln, [&](std::size_t i) { return fd[i].*m; });
  };
  demand("patch_radius", "m", "contact patch radius a_i = sqrt(2 r dr - dr^2)",
         &FrictionDemand::patch_radius);
  demand("tangential_ratio", "1", "tangential friction demand |F_t,i| / f_i",
         &FrictionDemand::tangential_ratio);
  demand("torsional_ratio", "1", "torsional friction demand |M_i| / (f_i a_i)",
         &FrictionDemand::torsional_ratio);
  demand("friction_utilization", "1",
         "limit-surface utilization (|F_t|/(mu f))^2 + (|M|/(c mu f a))^2 (slip at 1)",
         &FrictionDemand::utilization);
  demand("mu_needed", "1", "friction coefficient at which the utilization would be 1",
         &FrictionDemand::mu_needed);
  var("contact_locus", {"time", "finger", "dir"}, "m",
      "contact point on the object face in the object frame (Y_i, Z_i, Eq. 2)",
      [&](std::size_t i) { return S[i / 4].locus[(i / 2) % 2](static_cast<int>(i % 2)); });
  var("energy", {"time"}, "J", "total energy E (kinetic + potentials)",
      [&](std::size_t i) { return S[i].energy; });
  var("dissipated", {"time"}, "J", "energy dissipated since t = 0",
      [&](std::size_t i) { return S[i].dissipated; });
  var("setpoint_work", {"time"}, "J", "work done by setpoint changes since t = 0",
      [&](std::size_t i) { return S[i].setpoint_work; });
  var("audit_residual", {"time"}, "J", "E + dissipated - E(0) - setpoint_work", [&](std::size_t i) {
    return S[i].energy + S[i].dissipated - r.initial_energy - S[i].setpoint_work;
  });
  var("constraint_residual", {"time"}, "m/s", "rolling constraint residual |A v|",
      [&](std::size_t i) { return S[i].constraint_residual; });

  return out;
}

std::vector<RunNumber> run_numbers(const RunResult& r) {
  auto n = [](long v) { return static_cast<double>(v); };
  return {{"status_time", r.status_time, false},
          {"integrator_steps", n(r.stats.steps), true},
          {"integrator_rejected", n(r.stats.rejected), true},
          {"integrator_evaluations", n(r.stats.evaluations), true},
          {"integrator_jacobians", n(r.stats.jacobians), true},
          {"integrator_factorizations", n(r.stats.factorizations), true},
          {"integrator_min_dt", r.stats.min_dt, false},
          {"integrator_max_dt", r.stats.max_dt, false},
          {"wall_time", r.wall_seconds, false},
          {"max_constraint_residual", r.max_constraint_residual, false},
          {"max_audit_residual", r.max_audit_residual, false}};
}

const std::vector<Dimension>& run_dimensions() {
  static const std::vector<Dimension> d = {
      {"time", 0, {}, {}, "s", "time"},
      {"finger", 2, {1, 2}, {}, "1", "finger index i"},
      {"joint", 3, {1, 2, 3}, {}, "1", "joint index j (3: torsional fingertip joint)"},
      {"xyz", 3, {}, {"x", "y", "z"}, nullptr, "inertial axis"},
      {"quat", 4, {}, {"w", "x", "y", "z"}, nullptr, "quaternion component"},
      {"dir", 2, {}, {"Y", "Z"}, nullptr, "object-frame tangent direction"}};
  return d;
}

std::size_t dimension_size(const std::string& name, std::size_t n_time) {
  for (const Dimension& d : run_dimensions())
    if (name == d.name) return d.size ? d.size : n_time;
  throw Error("no dimension '" + name + "'");
}

const std::vector<std::string>& status_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v(8);
    for (RunStatus s : {RunStatus::Ok, RunStatus::ContactLost, RunStatus::Diverged,
                        RunStatus::Failed})
      v[static_cast<std::size_t>(s)] = to_string(s);
    v[4] = "missing";
    v[5] = "crashed";
    v[6] = "timeout";
    v[7] = to_string(RunStatus::OutOfMemory);
    return v;
  }();
  return names;
}

int status_code(const std::string& s) {
  if (s.empty()) return 4;  // no run wrote this row
  const auto& n = status_names();
  for (std::size_t i = 0; i < n.size(); ++i)
    if (s == n[i]) return static_cast<int>(i);
  return 3;
}

std::string run_file_reference_markdown() {
  std::string out = "### Dimensions\n\n| name | size | values | long_name |\n|---|---|---|---|\n";
  for (const Dimension& d : run_dimensions()) {
    std::string values;
    for (double v : d.values) values += (values.empty() ? "" : ", ") + std::to_string(static_cast<int>(v));
    for (const char* l : d.labels) values += (values.empty() ? "\"" : ", \"") + std::string(l) + "\"";
    if (!d.size) values = "the output grid [" + std::string(d.units) + "]";
    out += "| `" + std::string(d.name) + "` | " + (d.size ? std::to_string(d.size) : "N") + " | " +
           values + " | " + d.long_name + " |\n";
  }
  out += "\n### Variables (float64, or float32 with `output.precision: single`)\n\n"
         "| name | dims | units | long_name |\n|---|---|---|---|\n";
  RunResult empty;
  for (const RunVariable& v : run_variables(empty)) {
    std::string dims;
    for (const std::string& d : v.dims) dims += (dims.empty() ? "" : ", ") + d;
    std::string ln = v.long_name;
    for (std::size_t at = 0; (at = ln.find('|', at)) != std::string::npos; at += 2) ln.replace(at, 1, "\\|");
    out += "| `" + v.name + "` | " + dims + " | " + v.units + " | " + ln + " |\n";
  }
  out += "\n### Root attributes\n\n| name | type |\n|---|---|\n";
  for (const RunAttribute& a : run_attributes(empty, RunMetadata{}))
    out += "| `" + std::string(a.name) + "` | " +
           (a.type == RunAttribute::Type::Text ? "text"
            : a.type == RunAttribute::Type::Real ? "float64" : "int64") + " |\n";
  out += "\n### Status codes (a run file's `status`, a study file's int8 `status`)\n\n"
         "| code | name |\n|---|---|\n";
  for (std::size_t i = 0; i < status_names().size(); ++i)
    out += "| " + std::to_string(i) + " | `" + status_names()[i] + "` |\n";
  return out;
}

std::vector<RunCoordinate> run_coordinates(const RunResult& r) {
  std::vector<RunCoordinate> out;
  for (const Dimension& d : run_dimensions())
    out.push_back({d.name, d.size ? d.values : r.time, d.labels, d.units, d.long_name});
  return out;
}

std::vector<RunAttribute> run_attributes(const RunResult& r, const RunMetadata& meta) {
  std::vector<RunAttribute> a;
  auto text = [&](const char* name, std::string v) {
    a.push_back({name, RunAttribute::Type::Text, std::move(v), 0, 0});
  };
  text("schema", "torsim-run/1");
  text("Conventions", "CF-1.8");
  text("title", "torsim run: a dual soft-fingered hand with torsional fingertips holding a cube");
  text("source", torsim_version());
  text("history", meta.history);
  text("references", paper_reference());
  text("config_yaml", meta.config_yaml);
  text("git_commit", git_commit());
  text("plugins", plugins_json(meta.plugins));
  text("status", to_string(r.status));
  // The statuses a run reports itself (codes 0-3 of status_names()).
  std::string flags;
  for (std::size_t i = 0; i < 4; ++i) flags += (i ? ", " : "") + status_names()[i];
  text("status_flags", flags);
  text("status_message", r.status_message);
  for (const RunNumber& n : run_numbers(r)) {
    if (n.count)
      a.push_back({n.name, RunAttribute::Type::Integer, {}, 0, static_cast<long>(n.value)});
    else
      a.push_back({n.name, RunAttribute::Type::Real, {}, n.value, 0});
  }
  return a;
}

std::string output_target(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(path);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops > 32) throw Error(path + ": too many levels of symbolic links");
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) throw Error(path + ": cannot read the symbolic link: " + ec.message());
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st)) {
    if (fs::is_directory(st))
      throw Error(path + " is a folder: give a file name (e.g. " + (fs::path(path) / "run.h5").string() +
                  ")");
    if (!fs::is_regular_file(st))
      throw Error(path + " is not a regular file (a device, pipe or socket): torsim does not "
                         "replace it");
  }
  return p.lexically_normal().string();
}

void write_run_file(const std::string& path_given, const RunResult& r, const RunMetadata& meta) {
  H5::Exception::dontPrint();
  const std::string path = output_target(path_given);
  const std::string tmp = path + ".tmp";
  try {
    Writer w(tmp, meta.output.single.value_or(false),
             meta.output.compression.value_or(0));
    for (const RunCoordinate& c : run_coordinates(r)) {
      if (c.units)
        w.coord_numeric(c.name, c.values, c.units, c.long_name);
      else
        w.coord_labels(c.name, c.labels, c.long_name);
    }
    for (const RunVariable& v : run_variables(r)) {
      const auto& keep = meta.output.variables;
      if (!keep || std::find(keep->begin(), keep->end(), v.name) != keep->end()) w.variable(v);
    }
    for (const RunAttribute& a : run_attributes(r, meta)) {
      if (a.type == RunAttribute::Type::Text)
        w.root_attr(a.name, a.text);
      else if (a.type == RunAttribute::Type::Real)
        w.root_attr(a.name, a.real);
      else
        w.root_attr(a.name, a.integer);
    }
    w.flush();
    w.close();
  } catch (const H5::Exception& e) {
    std::remove(tmp.c_str());
    throw Error("cannot write " + path + ": HDF5: " + e.getDetailMsg() + h5::space_hint(path));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

}  // namespace torsim
