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
#include "core/image.hpp"
#include "spc/dmd_frame_patterns.hpp"
#include "spc/mat_file.hpp"
#include "spc/npy_file.hpp"
#include "spc/spc_capture.hpp"
#include "spc/spc_import.hpp"
#include "spc/spc_problem.hpp"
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

TEST_CASE("spc: DMD-frame patterns written by a Python script read back as their mirror means") {
  if (!have_numpy()) {
    MESSAGE("python3-numpy is not installed: skipped");
    return;
  }
  auto d = fresh_dir("dmd");
  // 9 frames of 16 x 12 mirrors (columns x rows) for an 8 x 6 image: 2 x 2 mirrors per pixel;
  // 0/255 binary frames and one 8-bit duty-cycle frame, PNGs written with zlib (no imaging
  // library), the list in the pattern compiler's "file set pattern bits" format, the readings
  // P x computed by NumPy from the frames, and the binned matrix as .npy for comparison.
  const std::string script = R"PY(
import numpy as np, sys, zlib, struct, json, os
d = sys.argv[1]
os.makedirs(d + '/cap/dmd')
def png(path, a):
    raw = b''.join(b'\x00' + bytes(row) for row in a.astype(np.uint8))
    def chunk(t, b):
        return struct.pack('>I', len(b)) + t + b + struct.pack('>I', zlib.crc32(t + b) & 0xffffffff)
    hdr = struct.pack('>IIBBBBB', a.shape[1], a.shape[0], 8, 0, 0, 0, 0)
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', hdr) + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))
rng = np.random.default_rng(7)
frames = [(rng.random((12, 16)) < 0.5) * 255 for _ in range(8)]
frames.append(rng.integers(0, 256, (12, 16)))
lines = ['# DMD frames in display order: file set pattern bits (hcsl patterns)']
for k, f in enumerate(frames):
    png(d + '/cap/dmd/spc_%04d.png' % k, f)
    lines.append('dmd/spc_%04d.png spc %d %d' % (k, k, 8 if k == 8 else 1))
open(d + '/cap/frames.txt', 'w').write('\n'.join(lines) + '\n')
P = np.array([f.reshape(6, 2, 8, 2).mean(axis=(1, 3)).ravel() / 255.0 for f in frames])
x = np.arange(48) * 0.25 + 1.0
np.save(d + '/binned.npy', P)
cap = {'format': 'hcsl-spc-capture', 'version': 1,
       'image': {'width_px': 8, 'height_px': 6, 'pixel_order': 'row-major'},
       'patterns': {'source': 'dmd-frames', 'frame_list': 'frames.txt'},
       'readings': [float(v) for v in P @ x]}
json.dump(cap, open(d + '/cap/capture.json', 'w'))
)PY";
  { std::ofstream(d / "make.py") << script; }
  REQUIRE(std::system((python() + " " + (d / "make.py").string() + " " + d.string()).c_str()) == 0);
  const SpcCapture cap = read_spc_capture(d / "cap");
  CHECK(cap.patterns.source == PatternSource::kDmdFrames);
  CHECK(cap.readings.size() == 9);
  const Eigen::MatrixXd binned = read_npy(d / "binned.npy");
  const Eigen::MatrixXd ours = read_dmd_frame_patterns(d / "cap" / "frames.txt", 8, 6);
  REQUIRE(ours.rows() == 9);
  REQUIRE(ours.cols() == 48);
  CHECK((ours - binned).cwiseAbs().maxCoeff() < 1e-15);
  // the problem: A x reproduces the readings NumPy computed (no offset: 0/1 mirror frames and
  // detector.offset_dn = 0)
  const SpcProblem p = build_spc_problem(cap);
  Eigen::VectorXd x(48), ax;
  for (int i = 0; i < 48; ++i) x[i] = i * 0.25 + 1.0;
  p.op->apply(x, ax);
  CHECK((ax - p.y).cwiseAbs().maxCoeff() < 1e-12);
  // a capture.json round trip keeps the source
  std::filesystem::copy_file(d / "cap" / "capture.json", d / "cap" / "capture.orig.json");
  write_spc_capture_json(d / "cap", cap, 9);
  CHECK(read_spc_capture(d / "cap").patterns.frame_list == "frames.txt");
  // bad input: a frame of another size, an image shape the frames do not bin onto, column-major
  hcsl::write_png(d / "cap" / "dmd" / "small.png", hcsl::Image(10, 12, 255.0f), 8);
  { std::ofstream(d / "cap" / "bad.txt") << "dmd/spc_0000.png spc 0 1\ndmd/small.png spc 1 1\n"; }
  CHECK(error_of([&] {
          read_dmd_frame_patterns(d / "cap" / "bad.txt", 8, 6);
        }).find("small.png: a 10 x 12 frame; the first frame (dmd/spc_0000.png) is 16 x 12") !=
        std::string::npos);
  CHECK(error_of([&] { read_dmd_frame_patterns(d / "cap" / "frames.txt", 5, 6); })
            .find("spc_0000.png: a 16 x 12 (columns x rows) frame cannot be binned onto the 5 x "
                  "6 image") != std::string::npos);
  SpcCapture cm = cap;
  cm.pixel_order = PixelOrder::kColumnMajor;
  CHECK(error_of([&] {
          validate_spc_capture(cm, "cap/capture.json", 9);
        }).find("image.pixel_order") != std::string::npos);
  CHECK(error_of([&] { read_frame_list(d / "cap" / "absent.txt"); }).find("absent.txt") !=
        std::string::npos);
  std::filesystem::remove_all(d);
}
