#pragma once
// The closed-loop logs a run writes into its output directory: the CSV (always) and, with
// --hdf5, the same columns as an HDF5 file beside it (docs/logs.md).
#include <string>
#include <utility>
#include <vector>

#include "ommpc/io/columns.hpp"
#include "output.hpp"

namespace ommpc::app {

/// ommpc::Error before a run when --hdf5 is asked of an ommpc built without HDF5.
void requireHdf5(bool wanted);

/// Writes `table` as out/<csvName> and, when `hdf5`, as out/<csvName without .csv>.h5 with the
/// root attributes `attributes` (and the ommpc version). Returns the CSV's path.
std::string writeLog(const OutputDir& out, const std::string& csvName, const io::ColumnTable& table,
                     bool hdf5, std::vector<std::pair<std::string, std::string>> attributes);

}  // namespace ommpc::app
