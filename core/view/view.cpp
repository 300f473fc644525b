#include "torsim/view.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "h5_util.hpp"
#include "torsim/config.hpp"
#include "torsim/error.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/shape.hpp"

namespace torsim {

// The page's template and its script (core/view/, embedded at build time).
extern const char* const kViewPageHtml;
extern const char* const kViewerJs;

namespace {

namespace fs = std::filesystem;

/// One variable of the chosen run: samples × components, row-major.
struct Series {
  std::vector<double> data;
  std::size_t width = 0;  ///< components per sample
  bool present = false;
};

class Source {
 public:
  Source(const std::string& path, long run) : path_(path) {
    H5::Exception::dontPrint();
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw Error(path + ": no such file");
    if (!H5::H5File::isHdf5(path.c_str()))
      throw Error(path + " is not a torsim file (not HDF5; torsim view reads the files of "
                         "torsim run and torsim study)");
    try {
      file_ = H5::H5File(path, H5F_ACC_RDONLY);
    } catch (const H5::Exception& e) {
      throw Error(path + ": cannot open: HDF5: " + e.getDetailMsg());
    }
    H5::Group root = file_.openGroup("/");
    schema_ = h5::string_attr(root, "schema");
    if (schema_ != "torsim-run/1" && schema_ != "torsim-study/1")
      throw Error(path + " is not a torsim file (schema '" + schema_ +
                  "', expected torsim-run/1 or torsim-study/1)");
    study_ = schema_ == "torsim-study/1";
    plugins_ = h5::string_attr(root, "plugins");
    const std::vector<double> time = read_1d("time");
    if (!study_) {
      if (run >= 0)
        throw Error(path + " is a run file (torsim-run/1): --run K is for a study file");
      status_ = h5::string_attr(root, "status");
      status_message_ = h5::string_attr(root, "status_message");
      status_time_ = number_attr(root, "status_time");
      config_yaml_ = h5::string_attr(root, "config_yaml");
      time_ = time;
      return;
    }
    // A study: the run whose `run` coordinate is K.
    const std::vector<double> runs = read_1d("run");
    if (runs.empty()) throw Error(path + ": the study file holds no runs");
    if (run < 0)
      throw Error(path + " is a study file (" + std::to_string(runs.size()) +
                  " runs): give the run to show with --run K (" + describe(runs) + ")");
    const auto it = std::find(runs.begin(), runs.end(), static_cast<double>(run));
    if (it == runs.end())
      throw Error(path + ": no run " + std::to_string(run) + " in this study file (" +
                  describe(runs) + ")");
    row_ = static_cast<hsize_t>(it - runs.begin());
    run_ = run;
    if (!exists("q"))
      throw Error(path + ": the study recorded no time series (output.series: false or "
                         "output.variables without q): there is nothing to replay");
    const std::vector<double> n_time = read_1d("n_time");
    const std::size_t n = row_ < n_time.size() ? static_cast<std::size_t>(n_time[row_]) : 0;
    time_.assign(time.begin(), time.begin() + static_cast<std::ptrdiff_t>(std::min(n, time.size())));
    std::vector<signed char> codes(runs.size());
    H5::DataSet st = file_.openDataSet("status");
    st.read(codes.data(), H5::PredType::NATIVE_SCHAR);
    std::stringstream meanings(h5::string_attr(st, "flag_meanings"));
    std::vector<std::string> names;
    for (std::string w; meanings >> w;) names.push_back(w);
    const int code = codes[row_];
    status_ = code >= 0 && code < static_cast<int>(names.size()) ? names[code]
                                                                 : "code " + std::to_string(code);
    status_message_ = h5::read_strings(file_, "status_message").at(row_);
    status_time_ = read_1d("status_time").at(row_);
    config_yaml_ = h5::read_strings(file_, "config_yaml").at(row_);
    // The swept keys' values of this run (the study's `swept` attribute names
    // them, one per line; each is a variable along `run`, numeric or text).
    if (root.attrExists("swept")) {
      std::stringstream keys(h5::string_attr(root, "swept"));
      for (std::string key; std::getline(keys, key);) {
        if (key.empty() || !exists(key)) continue;
        H5::DataSet ds = file_.openDataSet(key);
        if (ds.getTypeClass() == H5T_STRING) {
          swept_.emplace_back(key, h5::read_strings(file_, key).at(row_));
        } else {
          char b[32];
          std::snprintf(b, sizeof b, "%.6g", h5::read_array(file_, key).data.at(row_));
          swept_.emplace_back(key, b);
        }
      }
    }
  }

  bool exists(const std::string& name) { return file_.nameExists(name); }

  /// The variable's samples of the chosen run (a hyperslab of a study's row).
  Series series(const std::string& name) {
    Series s;
    if (!exists(name)) return s;
    H5::DataSet ds = file_.openDataSet(name);
    H5::DataSpace sp = ds.getSpace();
    std::vector<hsize_t> shape(static_cast<std::size_t>(sp.getSimpleExtentNdims()));
    sp.getSimpleExtentDims(shape.data());
    std::vector<hsize_t> start(shape.size(), 0), count = shape;
    std::size_t lead = 0;
    if (study_) {
      start[0] = row_;
      count[0] = 1;
      lead = 1;
    }
    if (shape.size() <= lead) return s;
    count[lead] = std::min<hsize_t>(count[lead], time_.size());
    s.width = 1;
    for (std::size_t k = lead + 1; k < shape.size(); ++k) s.width *= shape[k];
    s.data.resize(count[lead] * s.width);
    if (!s.data.empty()) {
      sp.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
      H5::DataSpace mem(static_cast<int>(count.size()), count.data());
      ds.read(s.data.data(), H5::PredType::NATIVE_DOUBLE, mem, sp);
    }
    s.present = true;
    return s;
  }

  const std::string& schema() const { return schema_; }
  bool study() const { return study_; }
  long run() const { return run_; }
  const std::vector<double>& time() const { return time_; }
  const std::string& status() const { return status_; }
  const std::string& status_message() const { return status_message_; }
  double status_time() const { return status_time_; }
  const std::string& config_yaml() const { return config_yaml_; }
  const std::string& plugins() const { return plugins_; }
  const std::vector<std::pair<std::string, std::string>>& swept() const { return swept_; }

 private:
  std::vector<double> read_1d(const std::string& name) {
    if (!exists(name)) throw Error(path_ + " is not a complete torsim file: no '" + name + "'");
    return h5::read_array(file_, name).data;
  }
  static double number_attr(const H5::Group& g, const char* name) {
    if (!g.attrExists(name)) return NAN;
    double v = NAN;
    g.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  }
  static std::string describe(const std::vector<double>& runs) {
    const auto [lo, hi] = std::minmax_element(runs.begin(), runs.end());
    char b[96];
    std::snprintf(b, sizeof b, "its runs are %.0f to %.0f", *lo, *hi);
    return b;
  }
  std::string path_;
  H5::H5File file_;
  std::string schema_, status_, status_message_, config_yaml_, plugins_;
  bool study_ = false;
  long run_ = -1;
  hsize_t row_ = 0;
  double status_time_ = NAN;
  std::vector<double> time_;
  std::vector<std::pair<std::string, std::string>> swept_;  ///< (key, value) of a study run
};

// ------------------------------------------------------------------ JSON

void number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  out += b;
}

void text(std::string& out, const std::string& s) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '<': out += "\\u003c"; break;  // never "</script>" inside the page
      default:
        if (c < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          out += b;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
}

/// Rows `rows` of a series as one flat array (or null when absent).
void rows_of(std::string& out, const Series& s, const std::vector<std::size_t>& rows) {
  if (!s.present) {
    out += "null";
    return;
  }
  out += '[';
  bool first = true;
  for (std::size_t r : rows)
    for (std::size_t k = 0; k < s.width; ++k) {
      if (!first) out += ',';
      first = false;
      const std::size_t i = r * s.width + k;
      number(out, i < s.data.size() ? s.data[i] : NAN);
    }
  out += ']';
}

/// The hand's proportions from the run's resolved config.
/// {"primitive": "box", "half_extent": [...]}: what the shape plugin says it
/// looks like (Shape::view), the plugin made from the run's own config; a
/// file from before shapes (object.size) holds a cube.
void object_json(std::string& out, const std::string& config_yaml, const YAML::Node& c,
                 const std::string& file) {
  Shape::View v;
  if (c["object"] && c["object"]["size"]) {
    v.half_extent = Vec3::Constant(0.5 * c["object"]["size"].as<double>());
  } else {
    try {
      const Registry reg(config_yaml_plugin_path(config_yaml, file, {}));
      const RunConfig rc = load_config_yaml(config_yaml, file, {}, reg);
      v = reg.create_as<const Shape>(PluginKind::Shape, rc.shape.name, rc.shape.params)->view();
    } catch (const Error& e) {
      throw Error(file + ": the object's shape (object.shape in its config_yaml) cannot be made: " +
                  e.what());
    }
  }
  out += "{\"primitive\":";
  text(out, v.primitive);
  out += ",\"half_extent\":[";
  for (int k = 0; k < 3; ++k) {
    if (k) out += ',';
    number(out, v.half_extent(k));
  }
  out += "]}";
}

std::string hand_json(const std::string& config_yaml, const std::string& file) {
  YAML::Node c;
  try {
    c = YAML::Load(config_yaml);
  } catch (const YAML::Exception& e) {
    throw Error(file + ": its config_yaml does not parse (" + std::string(e.what()) + ")");
  }
  try {
    const YAML::Node h = c["hand"];
    std::string out = "{\"link_lengths\":[";
    for (int k = 0; k < 3; ++k) {
      if (k) out += ',';
      number(out, h["link_lengths"][k].as<double>());
    }
    out += "],\"tip_radius\":";
    number(out, h["fingertip_radius"].as<double>());
    out += ",\"bases\":[";
    for (int i = 0; i < kFingers; ++i) {
      out += i ? ",[" : "[";
      for (int k = 0; k < 3; ++k) {
        if (k) out += ',';
        number(out, h["bases"][i][k].as<double>());
      }
      out += ']';
    }
    out += "],\"object\":";
    object_json(out, config_yaml, c, file);
    out += "}";
    return out;
  } catch (const YAML::Exception& e) {
    throw Error(file + ": its config_yaml lacks the hand's proportions (hand.link_lengths, "
                       "hand.fingertip_radius, hand.bases, object.shape): " +
                std::string(e.what()));
  }
}

/// The run's output step (output.dt), NaN when the config does not say.
double output_dt(const std::string& config_yaml) {
  try {
    const YAML::Node c = YAML::Load(config_yaml);
    if (c["output"] && c["output"]["dt"]) return c["output"]["dt"].as<double>();
  } catch (const YAML::Exception&) {
  }
  return NAN;
}

std::string read_text_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("torsim view needs " + std::string(what) + ": " + path +
                " not found (Debian's libjs-three; cmake/install-deps.sh installs it, "
                "TORSIM_THREE_DIR points elsewhere)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void replace(std::string& page, const std::string& mark, const std::string& with) {
  const std::size_t at = page.find(mark);
  if (at == std::string::npos) throw Error("torsim view: the page template lacks " + mark);
  page.replace(at, mark.size(), with);
}

/// One run's data for the page: meta, hand, frames and plots (JSON).
std::string run_json(const ViewOptions& o, long run, long& frames) {
  std::string data;
  try {
    Source src(o.input, run);
    for (const char* need : {"q", "object_position", "object_quaternion"})
      if (!src.exists(need))
        throw Error(o.input + " does not record '" + need +
                    "' (output.variables): the viewer needs q, object_position and "
                    "object_quaternion");
    const std::vector<double>& t = src.time();
    if (t.empty()) throw Error(o.input + ": the run has no samples");
    // Frames: the sample nearest to each k / fps, up to the last sample.
    std::vector<std::size_t> fr;
    for (long k = 0;; ++k) {
      const double tk = t.front() + k / o.fps;
      if (tk > t.back() + 1e-12) break;
      const auto it = std::lower_bound(t.begin(), t.end(), tk - 1e-12);
      std::size_t i = static_cast<std::size_t>(it - t.begin());
      if (i > 0 && (i == t.size() || tk - t[i - 1] < t[i] - tk)) --i;
      if (fr.empty() || fr.back() != i) fr.push_back(i);
    }
    if (fr.back() != t.size() - 1) fr.push_back(t.size() - 1);  // where it ended
    frames = static_cast<long>(fr.size());
    Series time_s;
    time_s.data = t;
    time_s.width = 1;
    time_s.present = true;

    const Series q = src.series("q"), x = src.series("object_position"),
                 quat = src.series("object_quaternion"), locus = src.series("contact_locus"),
                 force = src.series("normal_force"), strain = src.series("strain_potential"),
                 util = src.series("friction_utilization"),
                 vpos = src.series("virtual_position"), spos = src.series("setpoint_position"),
                 vatt = src.series("virtual_attitude"), satt = src.series("setpoint_attitude");
    Series pos_err, att_err;
    if (vpos.present && spos.present) {
      pos_err.present = true;
      pos_err.width = 1;
      for (std::size_t i = 0; i < t.size(); ++i) {
        double s2 = 0;
        for (int k = 0; k < 3; ++k) {
          const double d = vpos.data[3 * i + k] - spos.data[3 * i + k];
          s2 += d * d;
        }
        pos_err.data.push_back(std::sqrt(s2));
      }
    }
    if (vatt.present && satt.present) {
      att_err.present = true;
      att_err.width = 1;
      for (std::size_t i = 0; i < t.size(); ++i) att_err.data.push_back(vatt.data[i] - satt.data[i]);
    }

    // The plots' samples: kViewPlotBuckets buckets of consecutive samples,
    // each giving its first sample and, for every component of every plotted
    // series, the samples of its minimum and maximum, so that a spike is
    // drawn at its height however short it is.
    std::vector<std::size_t> pl;
    {
      const std::size_t stride = std::max<std::size_t>(
          1, (t.size() + kViewPlotBuckets - 1) / static_cast<std::size_t>(kViewPlotBuckets));
      const Series* plotted[] = {&force, &strain, &util, &pos_err, &att_err};
      for (std::size_t b0 = 0; b0 < t.size(); b0 += stride) {
        const std::size_t b1 = std::min(t.size(), b0 + stride);
        const std::size_t first = pl.size();
        pl.push_back(b0);
        for (const Series* s : plotted) {
          if (!s->present) continue;
          for (std::size_t k = 0; k < s->width; ++k) {
            std::size_t lo = b0, hi = b0;
            for (std::size_t i = b0; i < b1; ++i) {
              const double v = s->data[i * s->width + k];
              if (!std::isfinite(v)) continue;
              if (!std::isfinite(s->data[lo * s->width + k]) || v < s->data[lo * s->width + k]) lo = i;
              if (!std::isfinite(s->data[hi * s->width + k]) || v > s->data[hi * s->width + k]) hi = i;
            }
            pl.push_back(lo);
            pl.push_back(hi);
          }
        }
        std::sort(pl.begin() + static_cast<std::ptrdiff_t>(first), pl.end());
        pl.erase(std::unique(pl.begin() + static_cast<std::ptrdiff_t>(first), pl.end()), pl.end());
      }
      if (pl.back() != t.size() - 1) pl.push_back(t.size() - 1);
    }

    data.reserve(64 * 1024);
    data += "{\"meta\":{\"file\":";
    text(data, fs::path(o.input).filename().string());
    data += ",\"schema\":";
    text(data, src.schema());
    data += ",\"run\":";
    data += src.study() ? std::to_string(src.run()) : "null";
    data += ",\"status\":";
    text(data, src.status());
    data += ",\"status_time\":";
    number(data, src.status_time());
    data += ",\"status_message\":";
    text(data, src.status_message());
    data += ",\"plugins\":";
    text(data, src.plugins());
    data += ",\"swept\":[";
    for (std::size_t k = 0; k < src.swept().size(); ++k) {
      data += k ? ",[" : "[";
      text(data, src.swept()[k].first);
      data += ',';
      text(data, src.swept()[k].second);
      data += ']';
    }
    data += "],\"output_dt\":";
    number(data, output_dt(src.config_yaml()));
    data += ",\"config_yaml\":";
    text(data, src.config_yaml());
    data += ",\"source\":";
    text(data, torsim_version());
    data += "},\"hand\":";
    data += hand_json(src.config_yaml(), o.input);
    data += ",\"frames\":{\"t\":";
    rows_of(data, time_s, fr);
    data += ",\"q\":";
    rows_of(data, q, fr);
    data += ",\"x\":";
    rows_of(data, x, fr);
    data += ",\"quat\":";
    rows_of(data, quat, fr);
    data += ",\"locus\":";
    rows_of(data, locus, fr);
    data += ",\"force\":";
    rows_of(data, force, fr);
    data += ",\"strain\":";
    rows_of(data, strain, fr);
    data += ",\"utilization\":";
    rows_of(data, util, fr);
    data += "},\"plots\":{\"t\":";
    rows_of(data, time_s, pl);
    data += ",\"normal_force\":";
    rows_of(data, force, pl);
    data += ",\"strain_potential\":";
    rows_of(data, strain, pl);
    data += ",\"friction_utilization\":";
    rows_of(data, util, pl);
    data += ",\"position_error\":";
    rows_of(data, pos_err, pl);
    data += ",\"attitude_error\":";
    rows_of(data, att_err, pl);
    data += "}}";
  } catch (const H5::Exception& e) {
    throw Error(o.input + ": cannot read it as a torsim file: HDF5: " + e.getDetailMsg());
  }
  return data;
}

/// The `run` coordinates of a study file (empty for a run file).
std::vector<long> study_runs(const std::string& path) {
  H5::Exception::dontPrint();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || !H5::H5File::isHdf5(path.c_str())) return {};
  try {
    H5::H5File f(path, H5F_ACC_RDONLY);
    if (h5::string_attr(f.openGroup("/"), "schema") != "torsim-study/1" || !f.nameExists("run"))
      return {};
    std::vector<long> out;
    for (double v : h5::read_array(f, "run").data) out.push_back(static_cast<long>(v));
    return out;
  } catch (const H5::Exception&) {
    return {};
  }
}

}  // namespace

ViewReport write_view_page(const ViewOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(o.fps > 0 && o.fps <= 1000)) {
    std::ostringstream m;
    m << "--fps must be in (0, 1000] frames per simulated second, got " << o.fps;
    throw Error(m.str());
  }
  std::string output = o.output;
  if (output.empty()) output = fs::path(o.input).replace_extension(".html").string();
  std::error_code dir_ec;
  if (fs::is_directory(output, dir_ec))
    throw Error(output + " is a folder: give the page's file name (e.g. " +
                (fs::path(output) / fs::path(o.input).filename().replace_extension(".html")).string() +
                ")");
  const std::string target = output_target(output);  // a device or pipe is refused

  // The runs the page holds: one (a run file, or --run K), or several of a
  // study (--run K,K,A-B or all), chosen in the page by its #run=K.
  std::vector<long> runs = o.runs;
  if (runs.empty()) runs.push_back(o.run);
  if (o.all_runs) {
    runs = study_runs(o.input);
    if (runs.empty()) runs.push_back(0);  // let the run's own check say what the file is
  }
  if (runs.size() > static_cast<std::size_t>(kViewMaxRuns))
    throw Error(o.input + ": " + std::to_string(runs.size()) + " runs asked for one page (at most " +
                std::to_string(kViewMaxRuns) + ", ~0.1-0.3 MB each): give a subset, e.g. --run 0-" +
                std::to_string(kViewMaxRuns - 1));
  std::string data = "{\"order\":[";
  long frames = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (k) data += ',';
    data += std::to_string(runs[k]);
  }
  data += "],\"runs\":{";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    long n = 0;
    if (k) data += ',';
    data += '"';
    data += std::to_string(runs[k]);
    data += "\":";
    data += run_json(o, runs[k], n);
    frames += n;
  }
  data += "}}";

  const char* env = std::getenv("TORSIM_THREE_DIR");
  const std::string dir = env && *env ? env : TORSIM_THREE_DIR;
  std::string page = kViewPageHtml;
  replace(page, "/*@THREE@*/", read_text_file(dir + "/three.min.js", "three.js"));
  replace(page, "/*@ORBIT@*/",
          read_text_file(dir + "/examples/js/controls/OrbitControls.js", "three.js's OrbitControls"));
  replace(page, "/*@DATA@*/", data);
  replace(page, "/*@VIEWER@*/", kViewerJs);

  const std::string tmp = target + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw Error("cannot write " + output + " (creating " + tmp + ": " + std::strerror(errno) +
                  ")");
    out.write(page.data(), static_cast<std::streamsize>(page.size()));
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw Error("cannot write " + output + " (the disk may be full)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error("cannot rename " + tmp + " to " + target + ": " + ec.message());
  }
  ViewReport r;
  r.output = output;
  r.frames = frames;
  r.bytes = page.size();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace torsim
