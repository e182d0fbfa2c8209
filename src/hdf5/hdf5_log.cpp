#include "hdf5_log.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "ommpc/errors.hpp"

namespace ommpc::hdf5 {

namespace {

// One HDF5 handle, closed with its own function when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw IoError("HDF5 log: cannot " + what);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close_(id_); }
  operator hid_t() const { return id_; }  // NOLINT(google-explicit-constructor)

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t rc, const std::string& what) {
  if (rc < 0) throw IoError("HDF5 log: cannot " + what);
}

// HDF5 prints its error stack to stderr by default; ommpc reports errors itself.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// A variable-length UTF-8 string attribute (h5py reads it as a str).
void writeText(hid_t object, const std::string& name, const std::string& text) {
  const Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "make a string type");
  check(H5Tset_size(type, H5T_VARIABLE), "size attribute " + name);
  check(H5Tset_cset(type, H5T_CSET_UTF8), "set the character set of attribute " + name);
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar space");
  const Handle attr(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose, "create attribute " + name);
  const char* data = text.c_str();
  check(H5Awrite(attr, type, &data), "write attribute " + name);
}

void writeColumn(hid_t file, const io::Column& c, const Options& opt) {
  const hsize_t n = c.values.size();
  const Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, "make the space of " + c.name);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "make a dataset property list");
  if (n > 0 && opt.deflate > 0) {  // uncompressed: contiguous (chunks would round the size up)
    const hsize_t chunk = std::min<hsize_t>(n, 65536);
    check(H5Pset_chunk(dcpl, 1, &chunk), "chunk column " + c.name);
    check(H5Pset_shuffle(dcpl), "shuffle column " + c.name);
    check(H5Pset_deflate(dcpl, static_cast<unsigned>(opt.deflate)), "compress column " + c.name);
  }
  const hid_t fileType = c.integer ? H5T_STD_I64LE : H5T_IEEE_F64LE;
  const Handle set(
      H5Dcreate2(file, c.name.c_str(), fileType, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
      "create column " + c.name);
  if (c.integer) {
    std::vector<std::int64_t> v(c.values.begin(), c.values.end());
    check(H5Dwrite(set, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          "write column " + c.name);
  } else {
    check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.values.data()),
          "write column " + c.name);
  }
  writeText(set, "units", c.unit);
}

}  // namespace

std::string fileImage(const io::ColumnTable& table,
                      const std::vector<std::pair<std::string, std::string>>& attributes,
                      const Options& options) {
  if (options.deflate < 0 || options.deflate > 9)
    throw Error("HDF5 log: deflate level " + std::to_string(options.deflate) + " is not in 0..9");
  table.rows();  // equal lengths, distinct names
  const QuietErrors quiet;
  const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "make a file access property list");
  // The 1.10 file format: smaller object headers and chunk indexes than the 1.8 default (a log
  // has one dataset per column), readable by HDF5 1.10 and later (h5py on Debian bookworm).
  check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST), "set the file format");
  // HDF5 writes a temporary file (TMPDIR) that is read back and removed: the image of a file
  // still open (H5Fget_file_image) would carry the open-for-writing mark of its superblock.
  std::string path = (std::filesystem::temp_directory_path() / "ommpc-log-XXXXXX.h5").string();
  const int fd = ::mkstemps(path.data(), 3);
  if (fd < 0) throw IoError("HDF5 log: cannot create " + path + ": " + std::strerror(errno));
  ::close(fd);
  const struct Remove {
    std::string path;
    ~Remove() { std::remove(path.c_str()); }
  } remove{path};
  {
    const Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose,
                      "create " + path);
    for (const auto& [name, text] : attributes) writeText(file, name, text);
    std::string order;
    for (const io::Column& c : table.columns()) {
      writeColumn(file, c, options);
      order += (order.empty() ? "" : ",") + c.name;
    }
    writeText(file, "columns", order);  // the CSV's column order
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "write " + path);
  }
  std::ifstream in(path, std::ios::binary);
  std::string image((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw IoError("HDF5 log: cannot read back " + path);
  return image;
}

}  // namespace ommpc::hdf5
