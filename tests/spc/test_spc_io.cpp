// The SPC readers and the import: .npy against files NumPy wrote, .mat through libmatio
// (files written by matio here, and the real Rice Mug32), and every bad input named.
#include <doctest/doctest.h>
#include <matio.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "core/errors.hpp"
#include "spc/mat_file.hpp"
#include "spc/npy_file.hpp"
#include "spc/spc_capture.hpp"
#include "spc/spc_import.hpp"
#include "tests/spc/spc_test_util.hpp"

using namespace hcsl;
using namespace hcsl::spc;
using hcsl::spc::test::fresh_dir;

namespace {

// The system python3 (Debian's python3-numpy), else whatever python3 is on PATH.
std::string python() {
  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0)
    return "/usr/bin/python3";
  return "python3";
}
bool have_numpy() {
  return std::system((python() + " -c 'import numpy' >/dev/null 2>&1").c_str()) == 0;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const hcsl::Error& e) {
    return e.what();
  }
  return "";
}

// A v5 or v7.3 .mat with double variables (column-major data as MATLAB stores it).
void write_mat(const std::filesystem::path& path, mat_ft version,
               const std::vector<std::pair<std::string, Eigen::MatrixXd>>& vars) {
  mat_t* m = Mat_CreateVer(path.string().c_str(), nullptr, version);
  REQUIRE(m != nullptr);
  for (const auto& [name, value] : vars) {
    size_t dims[2] = {static_cast<size_t>(value.rows()), static_cast<size_t>(value.cols())};
    Eigen::MatrixXd copy = value;
    matvar_t* v = Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, copy.data(), 0);
    REQUIRE(v != nullptr);
    REQUIRE(Mat_VarWrite(m, v, MAT_COMPRESSION_NONE) == 0);
    Mat_VarFree(v);
  }
  Mat_Close(m);
}

Eigen::MatrixXd plus_minus_patterns(int k, int n, unsigned seed) {
  Eigen::MatrixXd a(k, n);
  unsigned s = seed;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    s = s * 1103515245u + 12345u;
    a.data()[i] = (s >> 16) & 1 ? 1.0 : -1.0;
  }
  return a;
}

}  // namespace

TEST_CASE("spc: npy reader reads arrays NumPy wrote in every supported layout") {
  if (!have_numpy()) {
    MESSAGE("python3-numpy is not installed: skipped");
    return;
  }
  auto d = fresh_dir("npy");
  const std::string script =
      "import numpy as np, sys\n"
      "d = sys.argv[1]\n"
      "a = np.arange(12, dtype='<f8').reshape(3, 4) * 0.5 - 1\n"
      "np.save(d + '/c_f8.npy', a)\n"
      "np.save(d + '/f_i2.npy', np.asfortranarray((a * 2).astype('<i2')))\n"
      "np.save(d + '/be_f8.npy', a.astype('>f8'))\n"
      "np.save(d + '/v_f4.npy', np.array([1.5, -2.25, 3.0], dtype='<f4'))\n"
      "np.save(d + '/b1.npy', np.array([[True, False]]))\n"
      "np.save(d + '/c16.npy', np.zeros(3, dtype=np.complex128))\n";
  { std::ofstream(d / "make.py") << script; }
  REQUIRE(std::system((python() + " " + (d / "make.py").string() + " " + d.string()).c_str()) == 0);
  const Eigen::MatrixXd c = read_npy(d / "c_f8.npy");
  REQUIRE(c.rows() == 3);
  REQUIRE(c.cols() == 4);
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 4; ++q) CHECK(c(r, q) == (r * 4 + q) * 0.5 - 1.0);
  CHECK(read_npy(d / "f_i2.npy") == 2.0 * c);
  CHECK(read_npy(d / "be_f8.npy") == c);
  const Eigen::MatrixXd v = read_npy(d / "v_f4.npy");
  CHECK(v.rows() == 3);
  CHECK(v.cols() == 1);
  CHECK(v(1, 0) == -2.25);
  CHECK(read_npy(d / "b1.npy")(0, 0) == 1.0);
  CHECK(error_of([&] { read_npy(d / "c16.npy"); }).find("unsupported dtype '<c16'") !=
        std::string::npos);
  // what we write, NumPy reads back
  Eigen::MatrixXd w(2, 3);
  w << 1, 2, 3, 4, 5, 6.25;
  write_npy(d / "ours.npy", w);
  const std::string check = python() + " -c \"import numpy as np; a = np.load('" +
                            (d / "ours.npy").string() +
                            "'); assert a.shape == (2, 3) and a[1, 2] == 6.25 and a[0, 1] == 2\"";
  CHECK(std::system(check.c_str()) == 0);
  CHECK(read_npy(d / "ours.npy") == w);
  std::filesystem::remove_all(d);
}

TEST_CASE("spc: npy reader refuses a file that is not .npy") {
  auto d = fresh_dir("npybad");
  std::ofstream(d / "x.npy") << "hello";
  const std::string e = error_of([&] { read_npy(d / "x.npy"); });
  CHECK(e.find("x.npy") != std::string::npos);
  CHECK(e.find("not a .npy file") != std::string::npos);
  std::filesystem::remove_all(d);
}

TEST_CASE("spc: mat reader reads v5 and v7.3 files and names a missing variable") {
  auto d = fresh_dir("mat");
  Eigen::MatrixXd a(2, 3);
  a << 1, 2, 3, 4, 5, 6;
  Eigen::MatrixXd y(2, 1);
  y << 7, 8;
  write_mat(d / "v5.mat", MAT_FT_MAT5, {{"A", a}, {"y", y}});
  CHECK(mat_file_version(d / "v5.mat") == "v5");
  CHECK(read_mat_variable(d / "v5.mat", "A") == a);
  CHECK(read_mat_variable(d / "v5.mat", "y") == y);
  write_mat(d / "v73.mat", MAT_FT_MAT73, {{"A", a}});
  if (std::filesystem::exists(d / "v73.mat") && mat_file_version(d / "v73.mat") == "v7.3") {
    CHECK(read_mat_variable(d / "v73.mat", "A") == a);
  } else {
    MESSAGE("this libmatio has no v7.3 (HDF5) support");
  }
  const std::string e = error_of([&] { read_mat_variable(d / "v5.mat", "Phi"); });
  CHECK(e.find("v5.mat") != std::string::npos);
  CHECK(e.find("no variable 'Phi'") != std::string::npos);
  CHECK(e.find("A, y") != std::string::npos);
  std::filesystem::remove_all(d);
}

TEST_CASE("spc: mat reader refuses an unsupported .mat version naming the file") {
  auto d = fresh_dir("matver");
  // A 128-byte MAT header with version 0x0300 (no such MAT version) and the "IM" endian tag.
  std::string header(128, ' ');
  const std::string text = "MATLAB 9.9 MAT-file, Platform: none";
  header.replace(0, text.size(), text);
  header[124] = 0x00;
  header[125] = 0x03;
  header[126] = 'I';
  header[127] = 'M';
  std::ofstream(d / "future.mat", std::ios::binary) << header << std::string(64, '\0');
  const std::string e = error_of([&] { read_mat_variable(d / "future.mat", "A"); });
  CHECK(e.find("future.mat") != std::string::npos);
  CHECK(e.find("not a MATLAB .mat file that libmatio can read") != std::string::npos);
  std::filesystem::remove_all(d);
}

TEST_CASE("spc: the Rice Mug32 file holds 410 +-1 patterns of 32 x 32 and 410 readings") {
  if (!test::have_mug32()) {
    MESSAGE("Mug32_singlepixcam.mat is absent (../shared/data/spc): skipped");
    return;
  }
  const Eigen::MatrixXd a = read_mat_variable(test::mug32_file(), "A");
  const Eigen::MatrixXd y = read_mat_variable(test::mug32_file(), "y");
  CHECK(mat_file_version(test::mug32_file()) == "v5");
  REQUIRE(a.rows() == 410);
  REQUIRE(a.cols() == 1024);
  CHECK((a.array().abs() == 1.0).all());
  CHECK(y.rows() == 410);
  CHECK(y.cols() == 1);
  CHECK(y.allFinite());
}

TEST_CASE("spc: import writes a capture that reads back, and refuses bad input writing nothing") {
  auto d = fresh_dir("import");
  const Eigen::MatrixXd a = plus_minus_patterns(20, 64, 7);
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(20, 1);
  for (int k = 0; k < 20; ++k) y(k, 0) = 0.25 * k - 1.0;
  Eigen::MatrixXd y_short = y.topRows(19);
  Eigen::MatrixXd y_nan = y;
  y_nan(3, 0) = std::numeric_limits<double>::quiet_NaN();
  write_mat(d / "ok.mat", MAT_FT_MAT5, {{"A", a}, {"y", y}, {"yshort", y_short}, {"ynan", y_nan}});
  SpcImportOptions o;
  o.source = d / "ok.mat";
  o.width_px = 8;
  o.height_px = 8;
  o.pixel_order = PixelOrder::kColumnMajor;
  SUBCASE("good input") {
    import_spc(o, d / "cap", false);
    const SpcCapture c = read_spc_capture(d / "cap");
    CHECK(c.width_px == 8);
    CHECK(c.pixel_order == PixelOrder::kColumnMajor);
    CHECK(c.readings.size() == 20);
    CHECK(c.readings[19] == 3.75);
    CHECK(read_npy(d / "cap" / "patterns.npy") == a);
    CHECK(is_spc_capture(d / "cap"));
  }
  struct Bad {
    const char* what;
    std::function<void(SpcImportOptions&)> change;
    std::vector<std::string> message_has;
  };
  const std::vector<Bad> bad = {
      {"missing variable", [](SpcImportOptions& x) { x.patterns = "B"; }, {"ok.mat", "'B'"}},
      {"count mismatch",
       [](SpcImportOptions& x) { x.readings = "yshort"; },
       {"ok.mat", "'yshort'", "19 readings for the 20 patterns"}},
      {"shape vs N", [](SpcImportOptions& x) { x.width_px = 4; }, {"ok.mat", "'A'", "N = 32"}},
      {"NaN reading",
       [](SpcImportOptions& x) { x.readings = "ynan"; },
       {"ok.mat", "'ynan'", "element 3", "NaN"}},
      {"not a mat", [&](SpcImportOptions& x) { x.source = d / "nothing.mat"; }, {"nothing.mat"}},
  };
  for (const auto& b : bad) {
    CAPTURE(b.what);
    SpcImportOptions x = o;
    b.change(x);
    const std::string e = error_of([&] { import_spc(x, d / "bad", false); });
    for (const auto& part : b.message_has) CHECK(e.find(part) != std::string::npos);
    CHECK(!std::filesystem::exists(d / "bad"));
  }
  std::filesystem::remove_all(d);
}
