// Reads one dataset of doubles back with the HDF5 C API (tests of the recorder's signals.h5).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <hdf5.h>

namespace aura::test {

struct H5Data {
  std::vector<unsigned long long> dims;
  std::vector<double> values;
  std::string unit;
};

inline H5Data read_h5(const std::filesystem::path& file, const std::string& dataset) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error(file.string() + ": HDF5 cannot open it");
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  if (d < 0) {
    H5Fclose(f);
    throw std::runtime_error(file.string() + ": no dataset " + dataset);
  }
  H5Data out;
  const hid_t space = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  std::size_t n = 1;
  for (hsize_t x : dims) {
    out.dims.push_back(x);
    n *= x;
  }
  out.values.resize(n);
  if (n > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data());
  if (H5Aexists(d, "unit") > 0) {
    const hid_t a = H5Aopen(d, "unit", H5P_DEFAULT);
    const hid_t type = H5Aget_type(a);
    std::string text(H5Tget_size(type), '\0');
    H5Aread(a, type, text.data());
    out.unit = text.c_str();
    H5Tclose(type);
    H5Aclose(a);
  }
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return out;
}

}  // namespace aura::test
