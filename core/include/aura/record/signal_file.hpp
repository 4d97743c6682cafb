// aura/record/signal_file.hpp -- time series in HDF5 (the recorder's signals.h5).
//
// One dataset per signal, of doubles, shape (N, columns) (columns 1: shape (N)), chunked
// (512 rows a chunk) and extendible along N (maximum unlimited), with string attributes
// "unit" and "description". append() buffers rows in memory; flush() extends each dataset,
// writes the buffered rows and flushes the file to the kernel (H5Fflush), so a crash loses at
// most what was appended since the last flush. Groups in a dataset's path ("/robot/t") are
// created as needed. Errors (disk full, an unwritable file) throw std::runtime_error naming the
// file, the dataset and the cause; after one, the file is left as it was at the last flush.
// THREAD: one thread at a time (the serial HDF5 library is not thread-safe).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace aura::record {

class SignalFile {
 public:
  // Creates (truncates) `file`. Throws std::runtime_error when it cannot.
  explicit SignalFile(const std::filesystem::path& file);
  ~SignalFile();
  SignalFile(const SignalFile&) = delete;
  SignalFile& operator=(const SignalFile&) = delete;

  // Declares a dataset; returns its id for append(). Throws on a bad path or an HDF5 error.
  int add(const std::string& path, std::size_t columns, const std::string& unit, const std::string& description);
  // Buffers one row of `columns` values (the dataset's width).
  void append(int id, const double* row);
  void append(int id, double value) { append(id, &value); }
  void flush();
  // Closes the file after a last flush (also done by the destructor, which logs instead of
  // throwing). Throws like flush().
  void close();

  std::uint64_t rows(int id) const;  // written and buffered
  std::size_t buffered_rows() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Dataset {
    std::string path;
    std::size_t columns = 1;
    long long id = -1;  // hid_t
    std::uint64_t written = 0;
    std::vector<double> pending;
  };
  [[noreturn]] void fail(const std::string& what, const std::string& dataset) const;
  void write_pending(Dataset& d);

  std::filesystem::path path_;
  long long file_ = -1;  // hid_t
  std::vector<Dataset> datasets_;
};

}  // namespace aura::record
