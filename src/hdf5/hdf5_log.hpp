#pragma once
// The HDF5 log (`ommpc sim ... --hdf5`, docs/logs.md): a closed-loop log's columns as one HDF5
// file, each column a 1-D dataset of its own (float64, or int64 for counts and codes) with a
// "units" attribute, and the run's metadata as attributes of the root group. Built only when
// CMake finds the HDF5 C library (libhdf5-dev); OMMPC_HAVE_HDF5 says whether it was.
#include <string>
#include <utility>
#include <vector>

#include "ommpc/io/columns.hpp"

namespace ommpc::hdf5 {

struct Options {
  /// Shuffle + deflate (zlib) level 0..9 of each column's chunks; 0 stores them uncompressed.
  int deflate = 1;
};

/// The bytes of the HDF5 file holding `table` and the root attributes `attributes` (name, text:
/// variable-length UTF-8 strings), for io::writeFileAtomic; HDF5 writes it as a temporary file
/// in TMPDIR, which is removed. ommpc::IoError naming the column when HDF5 fails.
std::string fileImage(const io::ColumnTable& table,
                      const std::vector<std::pair<std::string, std::string>>& attributes,
                      const Options& options = {});

}  // namespace ommpc::hdf5
