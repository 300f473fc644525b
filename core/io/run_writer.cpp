#include "torsim/run_writer.hpp"

#include <H5Cpp.h>
#include <hdf5_hl.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <filesystem>
#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "h5_util.hpp"
#include "run_record.hpp"
#include "run_variables.hpp"
#include "torsim/error.hpp"

namespace torsim {
namespace {

/// Silences std::cerr from silence() until destroyed. HDF5's C++ objects
/// print "H5File::~H5File - H5Fclose failed" (and a line per data set) to
/// std::cerr when their destructor's close fails too, as it does after a
/// failed write (a full disk): noise under torsim's own message.
class QuietCerr {
 public:
  void silence() {
    if (!saved_) saved_ = std::cerr.rdbuf(nullptr);
  }
  ~QuietCerr() {
    if (!saved_) return;
    std::cerr.rdbuf(saved_);
    std::cerr.clear();
  }

 private:
  std::streambuf* saved_ = nullptr;
};

class Writer {
 public:
  Writer(const std::string& path, bool single = false, int compression = 0)
      : file_(path, H5F_ACC_TRUNC, creation()),
        single_(single),
        compression_(compression) {}
  /// Destroyed during an exception or after abandon(): HDF5's destructors are quiet.
  ~Writer() {
    if (abandoned_ || std::uncaught_exceptions() > exceptions_) quiet_.silence();
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  /// A write failed: the file is left as it is (and removed by the caller).
  void abandon() { abandoned_ = true; }

  /// The root group keeps up to 256 attributes in compact storage: HDF5's
  /// default (8) moves them to dense storage, which makes a write ~8x slower.
  static H5::FileCreatPropList creation() {
    H5::FileCreatPropList p;
    H5Pset_attr_phase_change(p.getId(), 256, 200);
    return p;
  }

  void coord_numeric(const char* name, const std::vector<double>& v, const char* units,
                     const char* long_name, bool integer) {
    const hsize_t n = v.size();
    H5::DataSpace sp(1, &n);
    H5::DataSet ds =
        file_.createDataSet(name, integer ? H5::PredType::STD_I64LE : H5::PredType::NATIVE_DOUBLE, sp);
    if (n && integer) {
      const std::vector<long long> iv(v.begin(), v.end());
      ds.write(iv.data(), H5::PredType::NATIVE_LLONG);
    } else if (n) {
      ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
    }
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
    H5::DSetCreatPropList pl;
    if (compression_ > 0 && !v.data.empty()) {
      std::vector<hsize_t> chunk = shape;
      chunk[0] = std::min<hsize_t>(shape[0], RunFileStream::kBlock);  // as the stream's
      pl.setChunk(static_cast<int>(chunk.size()), chunk.data());
      pl.setShuffle();
      pl.setDeflate(compression_);
    }
    H5::DataSet ds = create(v.name.c_str(), shape, shape, pl, H5::DSetAccPropList::DEFAULT);
    if (!v.data.empty()) ds.write(v.data.data(), H5::PredType::NATIVE_DOUBLE);
    describe(ds, v.units.c_str(), v.long_name.c_str(), v.dims);
    written_.emplace_back(ds, v.dims);
  }

  /// Attaches the scales of every variable() written (attach_all).
  void attach_written() {
    std::vector<std::pair<const H5::DataSet*, const std::vector<std::string>*>> vars;
    for (const auto& [ds, dims] : written_) vars.emplace_back(&ds, &dims);
    attach_all(vars);
    written_.clear();
  }

  /// A variable written block by block (RunFileStream): `expected` samples
  /// along an extendible time dimension, chunked `rows` samples at a time,
  /// written straight to the file (no chunk cache: a chunk is written whole).
  H5::DataSet streamed(const char* name, const std::vector<std::string>& dims, hsize_t expected,
                       hsize_t rows, const char* units, const char* long_name) {
    std::vector<hsize_t> shape = {expected}, max = {H5S_UNLIMITED}, chunk = {rows};
    for (std::size_t k = 1; k < dims.size(); ++k) {
      shape.push_back(dimension_size(dims[k], 0));
      max.push_back(shape.back());
      chunk.push_back(shape.back());
    }
    H5::DSetCreatPropList pl;
    pl.setChunk(static_cast<int>(chunk.size()), chunk.data());
    if (compression_ > 0) {
      pl.setShuffle();
      pl.setDeflate(compression_);
    }
    H5::DSetAccPropList ap;
    H5Pset_chunk_cache(ap.getId(), 0, 0, 1.0);
    H5::DataSet ds = create(name, shape, max, pl, ap);
    describe(ds, units, long_name, dims);
    return ds;
  }

  /// Attaches the variables' dimension scales (each already a coordinate
  /// here), writing the attributes H5DSattach_scale would leave after
  /// attaching them in this order: each
  /// variable's DIMENSION_LIST (per dimension, a variable-length list of one
  /// object reference to its scale) and each scale's REFERENCE_LIST
  /// (compound {dataset: object reference, dimension: int}, in attach
  /// order). Written once each: H5DSattach_scale rewrites the scale's whole
  /// list per call, quadratic in the ~90 attachments of a run file.
  void attach_all(const std::vector<std::pair<const H5::DataSet*, const std::vector<std::string>*>>& vars) {
    struct BackRef {  // H5DS's ds_list_t
      hobj_ref_t ref;
      unsigned int dim_idx;
    };
    std::map<std::string, std::vector<BackRef>> back;
    std::map<std::string, hobj_ref_t> to_scale;
    for (const auto& [name, scale] : scales_) {
      hobj_ref_t r;
      check(H5Rcreate(&r, file_.getId(), name.c_str(), H5R_OBJECT, -1));
      to_scale[name] = r;
    }
    struct Type {  // closed on every path, the error's too
      hid_t id;
      ~Type() { H5Tclose(id); }
    };
    const Type vlen{H5Tvlen_create(H5T_STD_REF_OBJ)};
    for (const auto& [ds, dims] : vars) {
      hobj_ref_t self;
      check(H5Rcreate(&self, ds->getId(), ".", H5R_OBJECT, -1));
      std::vector<hobj_ref_t> refs(dims->size());
      std::vector<hvl_t> list(dims->size());
      for (std::size_t k = 0; k < dims->size(); ++k) {
        refs[k] = to_scale.at((*dims)[k]);
        list[k] = {1, &refs[k]};
        back[(*dims)[k]].push_back({self, static_cast<unsigned>(k)});
      }
      const hsize_t n = list.size();
      write_attribute(ds->getId(), DIMENSION_LIST, vlen.id, n, list.data());
    }
    const Type compound{H5Tcreate(H5T_COMPOUND, sizeof(BackRef))};
    H5Tinsert(compound.id, "dataset", HOFFSET(BackRef, ref), H5T_STD_REF_OBJ);
    H5Tinsert(compound.id, "dimension", HOFFSET(BackRef, dim_idx), H5T_NATIVE_INT);
    for (const auto& [name, list] : back)
      write_attribute(scales_.at(name).getId(), REFERENCE_LIST, compound.id, list.size(),
                      list.data());
  }

  /// A scalar variable-length UTF-8 string attribute, through the C API with
  /// one datatype and dataspace for all of them (the C++ API built both for
  /// each of a run file's ~170 string attributes).
  template <class Obj>
  void attr(Obj& o, const char* key, const std::string& value) {
    const hid_t a = H5Acreate2(o.getId(), key, vl_.type, vl_.space, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) throw H5::AttributeIException("attr", std::string("cannot create attribute ") + key);
    const char* c = value.c_str();
    const herr_t w = H5Awrite(a, vl_.type, &c);
    H5Aclose(a);
    if (w < 0) throw H5::AttributeIException("attr", std::string("cannot write attribute ") + key);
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
  bool single() const { return single_; }
  void close() {
    written_.clear();
    scales_.clear();
    file_.close();
  }

 private:
  QuietCerr quiet_;  ///< first: restored after every HDF5 member is gone
  int exceptions_ = std::uncaught_exceptions();
  bool abandoned_ = false;
  struct VlString {  ///< the string attributes' datatype and (scalar) dataspace
    hid_t type = H5Tcopy(H5T_C_S1), space = H5Screate(H5S_SCALAR);
    VlString() {
      if (type < 0 || space < 0 || H5Tset_size(type, H5T_VARIABLE) < 0 ||
          H5Tset_cset(type, H5T_CSET_UTF8) < 0)
        throw H5::DataTypeIException("Writer", "cannot make the string attribute type");
    }
    ~VlString() {
      if (type >= 0) H5Tclose(type);
      if (space >= 0) H5Sclose(space);
    }
    VlString(const VlString&) = delete;
    VlString& operator=(const VlString&) = delete;
  } vl_;

  static void check(herr_t e) {
    if (e < 0) throw H5::Exception("attach_all", "an HDF5 call failed");
  }
  static void write_attribute(hid_t on, const char* name, hid_t type, hsize_t n, const void* data) {
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t a = H5Acreate2(on, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t w = a < 0 ? -1 : H5Awrite(a, type, data);
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    check(a < 0 ? -1 : w);
  }

  H5::DataSet create(const char* name, const std::vector<hsize_t>& shape,
                     const std::vector<hsize_t>& max, const H5::DSetCreatPropList& pl,
                     const H5::DSetAccPropList& ap) {
    H5::DataSpace sp(static_cast<int>(shape.size()), shape.data(), max.data());
    return file_.createDataSet(
        name, single_ ? H5::PredType::IEEE_F32LE : H5::PredType::NATIVE_DOUBLE, sp, pl, ap);
  }
  void describe(H5::DataSet& ds, const char* units, const char* long_name,
                const std::vector<std::string>& dims) {
    attr(ds, "units", units);
    attr(ds, "long_name", long_name);
    std::string names;
    for (const std::string& d : dims) {
      if (!names.empty()) names.push_back(' ');
      names.append(d);
    }
    attr(ds, "dimensions", names);  // also readable without the scales
  }

  H5::H5File file_;
  bool single_;
  int compression_;
  std::map<std::string, H5::DataSet> scales_;
  std::vector<std::pair<H5::DataSet, std::vector<std::string>>> written_;  ///< by variable()
};

}  // namespace

using detail::Derived;
using detail::VariableSpec;
using detail::derive;
using detail::variable_specs;

namespace {

bool kept(const RunConfig::Output& output, const char* name) {
  const auto& keep = output.variables;
  return !keep || std::find(keep->begin(), keep->end(), name) != keep->end();
}

void write_coordinates(Writer& w, const RunResult& r) {
  for (const RunCoordinate& c : run_coordinates(r)) {
    if (c.units)
      w.coord_numeric(c.name, c.values, c.units, c.long_name, c.integer);
    else
      w.coord_labels(c.name, c.labels, c.long_name);
  }
}

void write_root_attributes(Writer& w, const RunResult& r, const RunMetadata& meta) {
  for (const RunAttribute& a : run_attributes(r, meta)) {
    if (a.type == RunAttribute::Type::Text)
      w.root_attr(a.name, a.text);
    else if (a.type == RunAttribute::Type::Real)
      w.root_attr(a.name, a.real);
    else
      w.root_attr(a.name, a.integer);
  }
}

/// FILE.tmp onto FILE (the written file is complete). An old FILE is removed
/// first: renamed over, ext4 (auto_da_alloc) starts writing the new file back
/// at once and evicts the old one's pages inside the rename, which the
/// caller then waits for. FILE is then absent for a moment,
/// never incomplete.
void rename_onto(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(std::filesystem::symlink_status(path, ec)))
    std::filesystem::remove(path, ec);
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

}  // namespace

void write_run_file(const std::string& path_given, const RunResult& r, const RunMetadata& meta) {
  H5::Exception::dontPrint();
  const std::string path = output_target(path_given);
  const std::string tmp = path + ".tmp";
  try {
    Writer w(tmp, meta.output.single.value_or(false), meta.output.compression.value_or(0));
    write_coordinates(w, r);
    for (const RunVariable& v : run_variables(r))
      if (kept(meta.output, v.name.c_str())) w.variable(v);
    w.attach_written();
    write_root_attributes(w, r, meta);
    w.flush();
    w.close();
  } catch (const H5::Exception& e) {
    std::remove(tmp.c_str());
    throw Error("cannot write " + path + ": HDF5: " + e.getDetailMsg() + h5::space_hint(path));
  }
  rename_onto(tmp, path);
}

struct RunFileStream::Impl {
  std::string path, tmp;
  HandParams hand;
  std::vector<const VariableSpec*> specs;  ///< the variables kept, in file order
  std::vector<std::size_t> offset;         ///< each one's block in `block` (kBlock × width)
  std::vector<H5::DataSet> sets;
  std::unique_ptr<double[]> block;  ///< sized once, not zero-filled
  std::size_t rows = 0;             ///< samples in `block`
  hsize_t written = 0, expected = 0, chunk = 0;
  Derived derived;
  std::optional<Writer> w;
  std::string error;  ///< the first HDF5 failure ("" if none)
  bool finished = false;
  bool direct = false;  ///< chunks written as they are (float64, no filters)

  void fail(const H5::Exception& e) {
    if (error.empty()) error = "HDF5: " + e.getDetailMsg();
  }

  /// Writes the samples held in `block` to rows [written, written + rows).
  void flush_block() {
    if (rows == 0) return;
    H5::Exception::dontPrint();  // per thread (see finish)
    if (direct) {
      // Double precision, no filters: the block of each variable is its
      // chunk's bytes (rows × width doubles, row-major), written as one
      // chunk without HDF5's selection and copy. A last, partial block is
      // zero-filled to the chunk (beyond the cut extent, never read).
      for (std::size_t k = 0; k < specs.size(); ++k) {
        const std::size_t width = specs[k]->width;
        double* data = block.get() + offset[k];
        std::fill(data + rows * width, data + chunk * width, 0.0);
        std::vector<hsize_t> at(specs[k]->dims.size(), 0);
        at[0] = written;
        if (H5Dwrite_chunk(sets[k].getId(), H5P_DEFAULT, 0, at.data(),
                           chunk * width * sizeof(double), data) < 0)
          throw H5::Exception("H5Dwrite_chunk", std::string("cannot write a chunk of ") + specs[k]->name);
      }
      written += rows;
      rows = 0;
      return;
    }
    for (std::size_t k = 0; k < specs.size(); ++k) {
      H5::DataSpace file = sets[k].getSpace();
      std::vector<hsize_t> start(specs[k]->dims.size(), 0), count = {rows};
      start[0] = written;
      for (std::size_t d = 1; d < specs[k]->dims.size(); ++d)
        count.push_back(dimension_size(specs[k]->dims[d], 0));
      file.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
      // The block in memory has the selection's shape (HDF5 then copies it
      // as one run instead of iterating element by element).
      H5::DataSpace mem(static_cast<int>(count.size()), count.data());
      sets[k].write(block.get() + offset[k], H5::PredType::NATIVE_DOUBLE, mem, file);
    }
    written += rows;
    rows = 0;
  }
};

RunFileStream::RunFileStream(const std::string& path_given, const RunConfig::Output& output,
                             const HandParams& hand, std::size_t expected)
    : impl_(std::make_unique<Impl>()) {
  H5::Exception::dontPrint();
  Impl& m = *impl_;
  m.path = output_target(path_given);
  m.tmp = m.path + ".tmp";
  m.hand = hand;
  m.expected = expected;
  m.chunk = std::min<hsize_t>(kBlock, std::max<hsize_t>(expected, 1));
  m.direct = !output.single.value_or(false) && output.compression.value_or(0) == 0 &&
             H5Tequal(H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE) > 0;
  std::size_t total = 0;
  for (const VariableSpec& v : variable_specs()) {
    if (!kept(output, v.name)) continue;
    m.specs.push_back(&v);
    m.offset.push_back(total);
    total += kBlock * v.width;
  }
  m.block.reset(new double[std::max<std::size_t>(total, 1)]);
  try {
    m.w.emplace(m.tmp, output.single.value_or(false), output.compression.value_or(0));
    for (const VariableSpec* v : m.specs)
      m.sets.push_back(m.w->streamed(v->name, v->dims, m.expected, m.chunk, v->units, v->long_name));
  } catch (const H5::Exception& e) {
    m.sets.clear();
    m.w.reset();
    std::remove(m.tmp.c_str());
    throw Error("cannot write " + m.path + ": HDF5: " + e.getDetailMsg() + h5::space_hint(m.path));
  }
}

RunFileStream::~RunFileStream() {
  if (impl_->finished) return;
  try {
    H5::Exception::dontPrint();  // per thread (see finish)
    QuietCerr quiet;  // the data sets' destructors, when their close fails too
    quiet.silence();
    impl_->sets.clear();
    if (impl_->w) impl_->w->abandon();
    impl_->w.reset();
  } catch (...) {
  }
  std::remove(impl_->tmp.c_str());
}

const std::string& RunFileStream::temporary() const { return impl_->tmp; }

void RunFileStream::add(double, const Sample& s) {
  Impl& m = *impl_;
  if (!m.error.empty()) return;
  if (m.written + m.rows == 0) m.derived.initial_energy = s.energy;
  derive(s, m.hand, m.derived);
  for (std::size_t k = 0; k < m.specs.size(); ++k)
    m.specs[k]->fill(s, m.derived, m.block.get() + m.offset[k] + m.rows * m.specs[k]->width);
  if (++m.rows < kBlock) return;
  try {
    m.flush_block();
  } catch (const H5::Exception& e) {
    m.fail(e);
  }
}

void RunFileStream::finish(const RunResult& r, const RunMetadata& meta) {
  // HDF5's automatic error printing is per thread (Debian's HDF5 is built
  // thread-safe), and a stream may be opened and fed on one thread and
  // finished on another (DeferredRunFile): silenced on each.
  H5::Exception::dontPrint();
  Impl& m = *impl_;
  try {
    if (m.error.empty()) {
      m.flush_block();
      if (m.written != r.time.size())
        throw Error("cannot write " + m.path + ": the stream took " + std::to_string(m.written) +
                    " samples, the run has " + std::to_string(r.time.size()));
      if (m.written != m.expected) {  // the run ended early
        for (std::size_t k = 0; k < m.sets.size(); ++k) {
          std::vector<hsize_t> shape = {m.written};
          for (std::size_t d = 1; d < m.specs[k]->dims.size(); ++d)
            shape.push_back(dimension_size(m.specs[k]->dims[d], 0));
          m.sets[k].extend(shape.data());
        }
      }
      write_coordinates(*m.w, r);
      std::vector<std::pair<const H5::DataSet*, const std::vector<std::string>*>> vars;
      for (std::size_t k = 0; k < m.sets.size(); ++k) vars.emplace_back(&m.sets[k], &m.specs[k]->dims);
      m.w->attach_all(vars);
      write_root_attributes(*m.w, r, meta);
      m.w->flush();
      m.sets.clear();
      m.w->close();
      m.w.reset();
    }
  } catch (const H5::Exception& e) {
    m.fail(e);
  }
  if (!m.error.empty())
    throw Error("cannot write " + m.path + ": " + m.error + h5::space_hint(m.path));
  rename_onto(m.tmp, m.path);
  m.finished = true;
}

}  // namespace torsim
