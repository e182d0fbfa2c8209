#pragma once
/// \file
/// Size limits of the CSV readers of the reference layer (trajectory, waypoint and path files).
#include <cstdint>

namespace ommpc::reference {

/// Checked before the data is stored, so that a hostile or mistaken file fails at once with a
/// ConfigError naming the limit (not after minutes and gigabytes with std::bad_alloc).  Raise
/// them through the options of the reader for larger files.
struct CsvLimits {
  std::uintmax_t maxBytes = std::uintmax_t{64} << 20;  ///< file size: 64 MiB
  int maxRows = 1'000'000;                             ///< data rows
  int maxColumns = 64;                                 ///< header fields
};

}  // namespace ommpc::reference
