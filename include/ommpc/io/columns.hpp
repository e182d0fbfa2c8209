#pragma once
/// \file columns.hpp
/// A time series as named columns of equal length: what every closed-loop log of ommpc is before
/// it is written, so that one writer makes the CSV (the default, docs/logs.md) and another an
/// HDF5 file (`--hdf5`, apps/hdf5_log.cpp) of exactly the same columns, names and units.
#include <cstddef>
#include <deque>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace ommpc::io {

struct Column {
  std::string name;  ///< the CSV header / HDF5 dataset name, e.g. "p.x"
  std::string unit;  ///< e.g. "m", "rad/s", "1" for a dimensionless value, "" for a count or code
  bool integer = false;  ///< written without a fraction (counts, status codes)
  std::vector<double> values;
};

class ColumnTable {
 public:
  /// Appends an empty column and returns it (the reference stays valid as columns are added);
  /// `reserve` rows are reserved.
  Column& add(std::string name, std::string unit, std::size_t reserve = 0, bool integer = false);
  /// Appends the column get(row) over `rows` (any sized range).
  template <class Rows, class Get>
  Column& addFrom(std::string name, std::string unit, const Rows& rows, Get get,
                  bool integer = false) {
    Column& c = add(std::move(name), std::move(unit), rows.size(), integer);
    for (const auto& r : rows) c.values.push_back(static_cast<double>(get(r)));
    return c;
  }
  const std::deque<Column>& columns() const { return columns_; }
  /// The number of rows (0 without columns). ommpc::Error when the columns' lengths differ or
  /// two columns share a name.
  std::size_t rows() const;
  /// The CSV text: a header line of the names, then one line per row, numbers with
  /// `precision` significant digits (integer columns without a fraction).
  void writeCsv(std::ostream& os, int precision = 9) const;

 private:
  std::deque<Column> columns_;
};

}  // namespace ommpc::io
