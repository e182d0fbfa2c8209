#include "ommpc/io/columns.hpp"

#include <iomanip>
#include <set>

#include "ommpc/errors.hpp"

namespace ommpc::io {

Column& ColumnTable::add(std::string name, std::string unit, std::size_t reserve, bool integer) {
  Column& c = columns_.emplace_back();
  c.name = std::move(name);
  c.unit = std::move(unit);
  c.integer = integer;
  c.values.reserve(reserve);
  return c;
}

std::size_t ColumnTable::rows() const {
  if (columns_.empty()) return 0;
  std::set<std::string> names;
  const std::size_t n = columns_.front().values.size();
  for (const Column& c : columns_) {
    if (!names.insert(c.name).second) throw Error("log column '" + c.name + "' appears twice");
    if (c.values.size() != n)
      throw Error("log column '" + c.name + "' has " + std::to_string(c.values.size()) +
                  " rows, column '" + columns_.front().name + "' " + std::to_string(n));
  }
  return n;
}

void ColumnTable::writeCsv(std::ostream& os, int precision) const {
  const std::size_t n = rows();
  for (std::size_t j = 0; j < columns_.size(); ++j) os << (j ? "," : "") << columns_[j].name;
  os << '\n' << std::setprecision(precision);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < columns_.size(); ++j) {
      if (j) os << ',';
      const Column& c = columns_[j];
      if (c.integer)
        os << static_cast<long long>(c.values[i]);
      else
        os << c.values[i];
    }
    os << '\n';
  }
}

}  // namespace ommpc::io
