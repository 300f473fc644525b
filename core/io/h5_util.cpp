#include "h5_util.hpp"

#include <filesystem>

#include <algorithm>
#include <sstream>

namespace torsim::h5 {

std::vector<std::string> datasets(H5::H5File& f) {
  std::vector<std::string> names;
  H5::Group g = f.openGroup("/");
  for (hsize_t i = 0; i < g.getNumObjs(); ++i)
    if (g.getObjTypeByIdx(i) == H5G_DATASET) names.push_back(g.getObjnameByIdx(i));
  return names;
}

namespace {
herr_t scale_name(hid_t, unsigned, hid_t scale, void* out) {
  char buf[256] = {};
  if (H5DSget_scale_name(scale, buf, sizeof buf) > 0) *static_cast<std::string*>(out) = buf;
  return 1;  // stop at the first scale
}
}  // namespace

std::vector<std::string> dim_names(const H5::DataSet& ds) {
  const int nd = ds.getSpace().getSimpleExtentNdims();
  std::vector<std::string> dims(static_cast<std::size_t>(nd));
  for (int k = 0; k < nd; ++k) {
    std::string n;
    if (H5DSget_num_scales(ds.getId(), static_cast<unsigned>(k)) > 0)
      H5DSiterate_scales(ds.getId(), static_cast<unsigned>(k), nullptr, scale_name, &n);
    dims[static_cast<std::size_t>(k)] = n;
  }
  return dims;
}

std::string string_attr(const H5::H5Object& o, const std::string& name) {
  if (!o.attrExists(name)) return "";
  H5::Attribute a = o.openAttribute(name);
  std::string v;
  a.read(a.getStrType(), v);
  return v;
}

Array read_array(H5::H5File& f, const std::string& name) {
  H5::DataSet ds = f.openDataSet(name);
  Array a;
  H5::DataSpace sp = ds.getSpace();
  a.shape.resize(static_cast<std::size_t>(sp.getSimpleExtentNdims()));
  if (!a.shape.empty()) sp.getSimpleExtentDims(a.shape.data());
  std::size_t n = 1;
  for (hsize_t s : a.shape) n *= s;
  a.data.resize(n);
  if (n) ds.read(a.data.data(), H5::PredType::NATIVE_DOUBLE);
  const std::string listed = string_attr(ds, "dimensions");
  if (!listed.empty()) {
    std::stringstream ss(listed);
    std::string d;
    while (ss >> d) a.dims.push_back(d);
  } else {
    a.dims = dim_names(ds);
  }
  a.units = string_attr(ds, "units");
  a.long_name = string_attr(ds, "long_name");
  return a;
}

std::vector<std::string> read_strings(H5::H5File& f, const std::string& name) {
  H5::DataSet ds = f.openDataSet(name);
  H5::DataSpace sp = ds.getSpace();
  hsize_t n = 1;
  if (sp.getSimpleExtentNdims() == 1) sp.getSimpleExtentDims(&n);
  std::vector<char*> buf(n, nullptr);
  H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
  st.setCset(H5T_CSET_UTF8);
  if (n) ds.read(buf.data(), st);
  std::vector<std::string> out;
  for (char* c : buf) out.emplace_back(c ? c : "");
  if (n) H5Dvlen_reclaim(st.getId(), sp.getId(), H5P_DEFAULT, buf.data());
  return out;
}

void root_attrs(H5::H5File& f, std::map<std::string, double>& numbers,
                std::map<std::string, std::string>& strings) {
  H5::Group g = f.openGroup("/");
  for (int i = 0; i < g.getNumAttrs(); ++i) {
    H5::Attribute a = g.openAttribute(static_cast<unsigned>(i));
    const std::string name = a.getName();
    const H5T_class_t c = a.getTypeClass();
    if (c == H5T_STRING) {
      std::string v;
      a.read(a.getStrType(), v);
      strings[name] = v;
    } else if (c == H5T_FLOAT || c == H5T_INTEGER) {
      double v = 0;
      a.read(H5::PredType::NATIVE_DOUBLE, &v);
      numbers[name] = v;
    }
  }
}

void write_string_attr(H5::H5Object& o, const std::string& name, const std::string& value) {
  H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
  st.setCset(H5T_CSET_UTF8);
  H5::Attribute a = o.createAttribute(name, st, H5::DataSpace(H5S_SCALAR));
  const char* c = value.c_str();
  a.write(st, &c);
}

void write_number_attr(H5::H5Object& o, const std::string& name, double value) {
  H5::Attribute a = o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}

void write_integer_attr(H5::H5Object& o, const std::string& name, long long value) {
  H5::Attribute a = o.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_LLONG, &value);
}

void write_scale(H5::H5File& f, const std::string& name, const std::vector<double>& values,
                 const std::string& units, const std::string& long_name, bool integer) {
  const hsize_t n = values.size();
  H5::DataSet ds = f.createDataSet(name, integer ? H5::PredType::STD_I64LE : H5::PredType::NATIVE_DOUBLE,
                                   H5::DataSpace(1, &n));
  if (n && integer) {
    const std::vector<long long> v(values.begin(), values.end());
    ds.write(v.data(), H5::PredType::NATIVE_LLONG);
  } else if (n) {
    ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
  }
  write_string_attr(ds, "units", units);
  write_string_attr(ds, "long_name", long_name);
  H5DSset_scale(ds.getId(), name.c_str());
}

void write_label_scale(H5::H5File& f, const std::string& name,
                       const std::vector<std::string>& labels, const std::string& long_name) {
  H5::DataSet ds = write_string_variable(f, name, "", labels);
  write_string_attr(ds, "long_name", long_name);
  H5DSset_scale(ds.getId(), name.c_str());
}

H5::DataSet write_variable(H5::H5File& f, const std::string& name, const Array& a, bool compress) {
  H5::DataSpace sp(static_cast<int>(a.shape.size()), a.shape.data());
  H5::DSetCreatPropList pl;
  std::size_t total = 1;
  for (hsize_t s : a.shape) total *= s;
  if (compress && total > 0 && a.shape.size() >= 2) {
    std::vector<hsize_t> chunk = a.shape;
    chunk[0] = 1;  // one run per chunk
    pl.setChunk(static_cast<int>(chunk.size()), chunk.data());
    pl.setShuffle();
    pl.setDeflate(1);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  pl.setFillValue(H5::PredType::NATIVE_DOUBLE, &nan);
  H5::DataSet ds = f.createDataSet(name, H5::PredType::NATIVE_DOUBLE, sp, pl);
  if (total) ds.write(a.data.data(), H5::PredType::NATIVE_DOUBLE);
  if (!a.units.empty()) write_string_attr(ds, "units", a.units);
  if (!a.long_name.empty()) write_string_attr(ds, "long_name", a.long_name);
  for (unsigned k = 0; k < a.dims.size(); ++k) {
    H5::DataSet scale = f.openDataSet(a.dims[k]);
    H5DSattach_scale(ds.getId(), scale.getId(), k);
  }
  return ds;
}

H5::DataSet write_string_variable(H5::H5File& f, const std::string& name, const std::string& dim,
                                  const std::vector<std::string>& values) {
  const hsize_t n = values.size();
  H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
  st.setCset(H5T_CSET_UTF8);
  H5::DataSet ds = f.createDataSet(name, st, H5::DataSpace(1, &n));
  std::vector<const char*> p;
  for (const std::string& v : values) p.push_back(v.c_str());
  // A small conversion buffer: HDF5 callocs the default 1 MB on every
  // variable-length write.
  H5::DSetMemXferPropList xfer;
  xfer.setBuffer(std::max<std::size_t>(64 * 1024, 32 * values.size()), nullptr, nullptr);
  if (n) ds.write(p.data(), st, H5::DataSpace::ALL, H5::DataSpace::ALL, xfer);
  if (!dim.empty()) {
    H5::DataSet scale = f.openDataSet(dim);
    H5DSattach_scale(ds.getId(), scale.getId(), 0);
  }
  return ds;
}

std::string space_hint(const std::string& path) {
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::absolute(path, ec).parent_path();
  const std::filesystem::space_info sp = std::filesystem::space(dir, ec);
  if (ec || sp.available >= (1u << 20)) return "";
  return " (the file system holding " + path + " is full: " + std::to_string(sp.available) +
         " bytes free)";
}

}  // namespace torsim::h5
