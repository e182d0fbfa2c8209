// The log table (io/columns.hpp) and its two writers: the CSV text and the HDF5 file, read back
// here with the HDF5 C library and compared bit for bit with the table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "ommpc/errors.hpp"
#include "ommpc/io/columns.hpp"
#include "ommpc/io/files.hpp"
#ifdef OMMPC_HAVE_HDF5
#include <hdf5.h>

#include "hdf5_log.hpp"
#endif

namespace {

using ommpc::io::ColumnTable;

ColumnTable sample() {
  ColumnTable t;
  auto& time = t.add("t", "s");
  auto& x = t.add("p.x", "m");
  auto& it = t.add("iterations", "", 0, true);
  for (int i = 0; i < 5; ++i) {
    time.values.push_back(0.01 * i);
    x.values.push_back(std::sin(0.3 * i) / 3.0);
    it.values.push_back(i * 7);
  }
  return t;
}

TEST(Columns, CsvHasTheHeaderAndOneLinePerRow) {
  std::ostringstream os;
  sample().writeCsv(os);
  std::istringstream in(os.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,p.x,iterations");
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 2) << line;
  }
  EXPECT_EQ(rows, 5);
  EXPECT_NE(os.str().find("\n0.04,0.310679695,28\n"), std::string::npos) << os.str();
  // an integer column has every digit (9 significant digits would round it to 1.23456789e+09)
  ColumnTable big;
  big.add("n", "", 0, true).values.push_back(1234567890);
  std::ostringstream ob;
  big.writeCsv(ob);
  EXPECT_EQ(ob.str(), "n\n1234567890\n");
}

TEST(Columns, UnequalLengthsAndRepeatedNamesAreErrors) {
  ColumnTable t = sample();
  t.add("short", "m").values.push_back(1.0);
  EXPECT_THROW(
      {
        try {
          t.rows();
        } catch (const ommpc::Error& e) {
          EXPECT_NE(std::string(e.what()).find("'short' has 1 rows"), std::string::npos);
          throw;
        }
      },
      ommpc::Error);
  ColumnTable u = sample();
  u.add("t", "s");
  EXPECT_THROW(u.rows(), ommpc::Error);
}

#ifdef OMMPC_HAVE_HDF5
std::vector<double> readDoubles(hid_t f, const char* name) {
  const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  const hid_t s = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(s, &n, nullptr);
  std::vector<double> v(n);
  EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  H5Sclose(s);
  H5Dclose(d);
  return v;
}

std::string readText(hid_t object, const char* name) {
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  const hid_t type = H5Aget_type(a);
  EXPECT_TRUE(H5Tis_variable_str(type) > 0) << name << ": not a variable-length string";
  EXPECT_EQ(H5Tget_cset(type), H5T_CSET_UTF8) << name;
  char* text = nullptr;
  EXPECT_GE(H5Aread(a, type, &text), 0) << name;
  std::string out = text ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Aclose(a);
  return out;
}

class Hdf5Log : public ::testing::TestWithParam<int> {};

TEST_P(Hdf5Log, ReadsBackBitForBitWithUnitsAndAttributes) {
  ColumnTable t = sample();
  auto& odd = t.add("odd", "1");
  odd.values = {std::numeric_limits<double>::denorm_min(), -0.0, 1e308, 1.0 / 3.0, -2.5};
  const auto path = (std::filesystem::temp_directory_path() /
                     ("ommpc-test-columns-" + std::to_string(GetParam()) + ".h5"))
                        .string();
  ommpc::io::writeFileAtomic(
      path,
      ommpc::hdf5::fileImage(t, {{"trajectory", "a </script> b"}, {"empty", ""}}, {GetParam()}));
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const auto& c : t.columns()) {
    const auto v = readDoubles(f, c.name.c_str());
    ASSERT_EQ(v.size(), c.values.size()) << c.name;
    for (std::size_t i = 0; i < v.size(); ++i)
      EXPECT_EQ(std::memcmp(&v[i], &c.values[i], sizeof(double)), 0) << c.name << "[" << i << "]";
    const hid_t d = H5Dopen2(f, c.name.c_str(), H5P_DEFAULT);
    EXPECT_EQ(readText(d, "units"), c.unit) << c.name;
    const hid_t type = H5Dget_type(d);
    EXPECT_EQ(H5Tget_class(type), c.integer ? H5T_INTEGER : H5T_FLOAT) << c.name;
    H5Tclose(type);
    H5Dclose(d);
  }
  EXPECT_EQ(readText(f, "trajectory"), "a </script> b");
  EXPECT_EQ(readText(f, "empty"), "");
  EXPECT_EQ(readText(f, "columns"), "t,p.x,iterations,odd");
  H5Fclose(f);
  std::filesystem::remove(path);
}
INSTANTIATE_TEST_SUITE_P(Deflate, Hdf5Log, ::testing::Values(0, 1, 9));

TEST(Hdf5Log, RejectsABadTableOrLevel) {
  ColumnTable t = sample();
  EXPECT_THROW(ommpc::hdf5::fileImage(t, {}, {10}), ommpc::Error);
  t.add("short", "m").values.push_back(1.0);
  EXPECT_THROW(ommpc::hdf5::fileImage(t, {}), ommpc::Error);
}
#endif

}  // namespace
