// The reconstruction implements only the aligned layout of capture format version 1: a
// calibrated (version-2) capture is refused at its entry point with one error naming the key.
#include <doctest/doctest.h>

#include "core/capture.hpp"
#include "recon/problem.hpp"
#include "tests/core/capture_v2_fixtures.hpp"
#include "tests/test_support.hpp"

TEST_CASE("capture v2: the aligned reconstruction refuses a calibrated capture") {
  hcsl::Capture c = capture_v2_fixtures::make_v2_capture();
  c.directory = "some/capture";
  auto e = hcsl::test::config_error_of([&] {
    (void)hcsl::recon::load_aligned_problem(c, "white", hcsl::recon::PreprocessOptions{});
  });
  CHECK(e.file() == "some/capture/capture.json");
  CHECK(e.key_path() == "geometry.model");
  CHECK(std::string(e.message()).find("recon::load_aligned_problem") != std::string::npos);
  CHECK(std::string(e.message()).find("needs 'aligned-orthographic'") != std::string::npos);
}
