// Output files: .npy (checked against NumPy itself) and the atomic write-then-rename rule.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "storage/atomic_file.h"
#include "storage/npy.h"
#include "python_reference.h"
#include "test_files.h"

namespace focustune::test {
namespace {

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::vector<float> ramp(size_t n) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = 0.25f * static_cast<float>(i) - 3.0f;
  return v;
}

TEST(Npy, HeaderIsNumpysAndRoundTrips) {
  // numpy.save(f, np.zeros((64, 60, 80), np.float32)) writes exactly this 128-byte header.
  const std::string h = storage::npy_header({64, 60, 80});
  ASSERT_EQ(h.size(), 128u);
  EXPECT_EQ(h.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_EQ(h.substr(10), "{'descr': '<f4', 'fortran_order': False, 'shape': (64, 60, 80), }" +
                              std::string(128 - 10 - 65 - 1, ' ') + "\n");
  EXPECT_NE(storage::npy_header({7}).find("'shape': (7,)"), std::string::npos);  // a 1-tuple keeps its comma

  const std::string path = temp_path("roundtrip.npy");
  storage::write_npy(path, {3, 5, 7}, ramp(105));
  const storage::NpyArray a = storage::read_npy(path);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{3, 5, 7}));
  EXPECT_EQ(a.data, ramp(105));
  std::remove(path.c_str());
}

TEST(Npy, NumpyReadsOursAndWeReadNumpys) {
  FT_REQUIRE_PYTHON(python, "numpy");
  const std::string ours = temp_path("ours.npy"), theirs = temp_path("theirs.npy");
  storage::write_npy(ours, {2, 3, 4}, ramp(24));
  const char* script = R"PY(
import sys, numpy as np
a = np.load(sys.argv[1])
expected = (np.arange(24, dtype=np.float32) * 0.25 - 3).reshape(2, 3, 4)
assert a.dtype == np.float32 and a.shape == (2, 3, 4) and (a == expected).all(), (a.dtype, a.shape)
np.save(sys.argv[2], (expected.transpose(2, 0, 1) * 2).copy())
)PY";
  ASSERT_EQ(run_python(python, script, shell_quote(ours) + " " + shell_quote(theirs)), 0);
  const storage::NpyArray b = storage::read_npy(theirs);
  ASSERT_EQ(b.shape, (std::vector<int64_t>{4, 2, 3}));
  const std::vector<float> r = ramp(24);
  EXPECT_EQ(b.data[0 * 6 + 1 * 3 + 2], 2 * r[1 * 12 + 2 * 4 + 0]);  // b[c][i][j] = 2 a[i][j][c]
  EXPECT_EQ(b.data[3 * 6 + 0 * 3 + 1], 2 * r[0 * 12 + 1 * 4 + 3]);
  std::remove(ours.c_str());
  std::remove(theirs.c_str());
}

TEST(Npy, BadFilesAndShapesAreNamedErrors) {
  const std::string path = temp_path("bad.npy");
  try {
    storage::write_npy(path, {2, 3}, ramp(5));
    ADD_FAILURE() << "a count that is not the shape's product was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
  }
  EXPECT_FALSE(exists(path));
  write_bytes(path, "\x93NUMPY\x01\x00garbage");
  try {
    storage::read_npy(path);
    ADD_FAILURE() << "a corrupt header was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(AtomicFile, ReplacesWholeOrNotAtAll) {
  const std::string path = temp_path("atomic.bin");
  storage::write_file_atomically(path, std::string("old contents"));
  {
    storage::AtomicFile f(path);
    f.write("new", 3);
    EXPECT_TRUE(exists(f.temp_path()));
    EXPECT_EQ(read_bytes(path), "old contents");  // nothing replaced before commit
    // Destroyed without commit(): as if the writer failed half way.
  }
  EXPECT_EQ(read_bytes(path), "old contents");
  std::string temp;
  {
    storage::AtomicFile f(path);
    temp = f.temp_path();
    f.write("new contents", 12);
    f.commit();
  }
  EXPECT_EQ(read_bytes(path), "new contents");
  EXPECT_FALSE(exists(temp));

  try {
    storage::write_file_atomically("/nonexistent/dir/out.npy", std::string("x"));
    ADD_FAILURE() << "writing into a missing directory succeeded";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/out.npy"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace focustune::test
