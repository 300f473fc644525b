// Small HDF5 helpers (internal): reading whole datasets and attributes,
// dimension-scale names, writing variables with dimension scales. Every
// caller keeps all HDF5 calls on one thread.
#pragma once

#include <H5Cpp.h>
#include <hdf5_hl.h>

#include <limits>
#include <map>
#include <string>
#include <vector>

namespace torsim::h5 {

struct Array {
  std::vector<std::string> dims;
  std::vector<hsize_t> shape;
  std::vector<double> data;
  std::string units, long_name;
};

/// Names of the datasets in the root group.
std::vector<std::string> datasets(H5::H5File& f);
/// The dimension-scale names attached to each dimension of a dataset.
std::vector<std::string> dim_names(const H5::DataSet& ds);
/// A float dataset, whole.
Array read_array(H5::H5File& f, const std::string& name);
/// A 1-D (or scalar) variable-length string dataset.
std::vector<std::string> read_strings(H5::H5File& f, const std::string& name);
/// A string attribute of an object ("" if absent).
std::string string_attr(const H5::H5Object& o, const std::string& name);
/// Root attributes by kind.
void root_attrs(H5::H5File& f, std::map<std::string, double>& numbers,
                std::map<std::string, std::string>& strings);

/// Writes a string attribute (UTF-8, variable length).
void write_string_attr(H5::H5Object& o, const std::string& name, const std::string& value);
void write_number_attr(H5::H5Object& o, const std::string& name, double value);
void write_integer_attr(H5::H5Object& o, const std::string& name, long long value);

/// A dimension coordinate, numeric (int64 when `integer`: an index) or labelled.
void write_scale(H5::H5File& f, const std::string& name, const std::vector<double>& values,
                 const std::string& units, const std::string& long_name, bool integer = false);
void write_label_scale(H5::H5File& f, const std::string& name,
                       const std::vector<std::string>& labels, const std::string& long_name);
/// A float64 variable attached to existing scales (chunked + deflate when `compress`).
H5::DataSet write_variable(H5::H5File& f, const std::string& name, const Array& a, bool compress);
/// A 1-D string variable along `dim`.
H5::DataSet write_string_variable(H5::H5File& f, const std::string& name, const std::string& dim,
                                  const std::vector<std::string>& values);

/// " (the file system holding PATH is full: N bytes free)" when it has less
/// than 1 MiB left, else "": the likely cause of a failed write, in its message.
std::string space_hint(const std::string& path);

}  // namespace torsim::h5
