#include "aura/record/signal_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <hdf5.h>
#include <spdlog/spdlog.h>

namespace aura::record {

namespace {

constexpr hsize_t kChunkRows = 512;

// The serial library prints its error stack to stderr by default; the recorder reports
// errors itself, once, with the file and the cause. And it closes every file itself, so
// the library's exit handler is not registered (H5dont_atexit, before anything else
// initialises the library): after a write fails on a full disk, H5Fclose fails and leaves
// an ID whose file is already freed, which that handler would close again at exit and
// crash (a known HDF5 defect; the data of that file is lost either way).
void silence_hdf5() {
  static const bool done = [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

void set_string_attribute(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attribute = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (attribute >= 0) {
    H5Awrite(attribute, type, value.empty() ? "" : value.c_str());
    H5Aclose(attribute);
  }
  H5Sclose(space);
  H5Tclose(type);
}

}  // namespace

SignalFile::SignalFile(const std::filesystem::path& file) : path_(file) {
  silence_hdf5();
  errno = 0;
  file_ = H5Fcreate(file.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) fail("cannot create the HDF5 file", "");
}

SignalFile::~SignalFile() {
  try {
    close();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
  }
  for (auto& d : datasets_)
    if (d.id >= 0) H5Dclose(d.id);
  if (file_ >= 0) H5Fclose(file_);
}

void SignalFile::fail(const std::string& what, const std::string& dataset) const {
  std::string message = path_.string();
  if (!dataset.empty()) message.append(": ").append(dataset);
  message.append(": ").append(what);
  if (errno != 0) message.append(" (").append(std::strerror(errno)).append(")");
  throw std::runtime_error(message);
}

int SignalFile::add(const std::string& path, std::size_t columns, const std::string& unit,
                    const std::string& description) {
  if (file_ < 0) fail("the file is closed", path);
  if (path.empty() || path.front() != '/' || columns == 0) fail("expected an absolute dataset path and >= 1 column", path);
  const int rank = columns == 1 ? 1 : 2;
  const hsize_t dims[2] = {0, columns};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, columns};
  const hsize_t chunk[2] = {kChunkRows, columns};
  const hid_t space = H5Screate_simple(rank, dims, max_dims);
  const hid_t create = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(create, rank, chunk);
  const hid_t link = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(link, 1);
  errno = 0;
  const hid_t id = H5Dcreate2(file_, path.c_str(), H5T_NATIVE_DOUBLE, space, link, create, H5P_DEFAULT);
  H5Pclose(link);
  H5Pclose(create);
  H5Sclose(space);
  if (id < 0) fail("cannot create the dataset", path);
  set_string_attribute(id, "unit", unit);
  set_string_attribute(id, "description", description);
  datasets_.push_back(Dataset{path, columns, id, 0, {}});
  return static_cast<int>(datasets_.size() - 1);
}

void SignalFile::append(int id, const double* row) {
  Dataset& d = datasets_.at(static_cast<std::size_t>(id));
  d.pending.insert(d.pending.end(), row, row + d.columns);
}

void SignalFile::write_pending(Dataset& d) {
  if (d.pending.empty()) return;
  const hsize_t n = d.pending.size() / d.columns;
  const int rank = d.columns == 1 ? 1 : 2;
  const hsize_t new_dims[2] = {d.written + n, d.columns};
  errno = 0;
  if (H5Dset_extent(d.id, new_dims) < 0) fail("cannot extend the dataset", d.path);
  const hid_t file_space = H5Dget_space(d.id);
  const hsize_t start[2] = {d.written, 0};
  const hsize_t count[2] = {n, d.columns};
  H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t memory = H5Screate_simple(rank, count, nullptr);
  const herr_t status = H5Dwrite(d.id, H5T_NATIVE_DOUBLE, memory, file_space, H5P_DEFAULT, d.pending.data());
  H5Sclose(memory);
  H5Sclose(file_space);
  if (status < 0) fail("cannot write rows", d.path);
  d.written += n;
  d.pending.clear();
}

void SignalFile::flush() {
  if (file_ < 0) return;
  for (auto& d : datasets_) write_pending(d);
  errno = 0;
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) fail("cannot flush the file", "");
}

void SignalFile::close() {
  if (file_ < 0) return;
  try {
    flush();
  } catch (...) {
    for (auto& d : datasets_) {
      if (d.id >= 0) H5Dclose(d.id);
      d.id = -1;
    }
    H5Fclose(file_);
    file_ = -1;
    throw;
  }
  for (auto& d : datasets_) {
    H5Dclose(d.id);
    d.id = -1;
  }
  errno = 0;
  const herr_t status = H5Fclose(file_);
  file_ = -1;
  if (status < 0) fail("cannot close the file", "");
}

std::uint64_t SignalFile::rows(int id) const {
  const Dataset& d = datasets_.at(static_cast<std::size_t>(id));
  return d.written + d.pending.size() / d.columns;
}

std::size_t SignalFile::buffered_rows() const {
  std::size_t n = 0;
  for (const auto& d : datasets_) n += d.pending.size() / d.columns;
  return n;
}

}  // namespace aura::record
