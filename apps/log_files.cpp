#include "log_files.hpp"

#include <sstream>

#include "ommpc/errors.hpp"
#include "ommpc/version.hpp"
#ifdef OMMPC_HAVE_HDF5
#include "hdf5_log.hpp"
#endif

namespace ommpc::app {

void requireHdf5(bool wanted) {
#ifndef OMMPC_HAVE_HDF5
  if (wanted)
    throw Error(
        "--hdf5: this ommpc was built without the HDF5 library (install libhdf5-dev, e.g. with "
        "scripts/setup.sh, and rebuild)");
#else
  (void)wanted;
#endif
}

std::string writeLog(const OutputDir& out, const std::string& csvName, const io::ColumnTable& table,
                     bool hdf5, std::vector<std::pair<std::string, std::string>> attributes) {
  std::ostringstream os;
  table.writeCsv(os);
  const std::string csv = out.write(csvName, os.str());
  if (hdf5) {
    requireHdf5(true);
#ifdef OMMPC_HAVE_HDF5
    const std::string stem = csvName.size() > 4 && csvName.ends_with(".csv")
                                 ? csvName.substr(0, csvName.size() - 4)
                                 : csvName;
    attributes.emplace_back("ommpc_version", kVersionString);
    out.write(stem + ".h5", hdf5::fileImage(table, attributes));
#endif
  }
  return csv;
}

}  // namespace ommpc::app
