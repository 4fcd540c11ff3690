// The patterns file's compilers: a set whose band lies entirely off the DMD (all-black frames
// under a capture skeleton that would claim lit stripes) is refused, naming the file, the set,
// its band and the DMD's wavelength span; the span agrees with the design report's.
#include <doctest/doctest.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "optics/design_metrics.hpp"
#include "optics/pattern_compiler.hpp"
#include "optics/pattern_file.hpp"
#include "optics/projector.hpp"
#include "tests/test_support.hpp"

using namespace hcsl::optics;
using hcsl::test::TempDir;
using hcsl::test::write_text;

namespace {

const std::string kProjector =
    std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json";

std::string patterns_json(const std::string& second_band) {
  return fmt::format(
      R"({{ "projector": "{}", "stripes": 16, "bits": 1, "seed": 3,
  "pattern_sets": [
    {{ "name": "red", "patterns": 4, "probability": 0.5, "band": {{ "min_nm": 610 }} }},
    {{ "name": "far", "patterns": 4, "probability": 0.5, "band": {} }} ] }})",
      kProjector, second_band);
}

}  // namespace

TEST_CASE("pattern file: the DMD's first-order span lies within the design report's band") {
  ProjectorDesign design = load_projector_file(kProjector);
  ProjectorModel model(design, 16);
  const auto [lo, hi] = dmd_first_order_span_nm(model);
  // A second method: the report takes the axis edges, the span the outermost line centres, so
  // the span sits inside the report's band by less than one line (one column pitch) per end.
  const DesignSummary s = evaluate_design(design).summary;
  CHECK(lo >= s.band_on_dmd_min_nm);
  CHECK(hi <= s.band_on_dmd_max_nm);
  CHECK(lo - s.band_on_dmd_min_nm < s.nm_per_column_pitch);
  CHECK(s.band_on_dmd_max_nm - hi < s.nm_per_column_pitch);
  CHECK(lo < 610.0);  // the red set of the thesis is on the DMD
  CHECK(hi > 610.0);
}

TEST_CASE("pattern file: a band entirely off the DMD is an error naming file, set, band, span") {
  TempDir t;
  ProjectorDesign design = load_projector_file(kProjector);
  ProjectorModel model(design, 16);
  const auto [lo, hi] = dmd_first_order_span_nm(model);
  const std::string span = fmt::format("the DMD receives {:.1f}-{:.1f} nm", lo, hi);

  // Above the span: 50 nm past its red end.
  const double above = std::ceil(hi + 50.0);
  write_text(t.path / "above.json", patterns_json(fmt::format(R"({{ "min_nm": {:g} }})", above)));
  PatternFile pf = load_pattern_file(t.path / "above.json");
  CHECK_THROWS_WITH_AS(
      make_pattern_compilers(pf, model),
      doctest::Contains(fmt::format("above.json: pattern_sets[1] 'far': band {:g}-inf nm passes no "
                                    "mirror: {}",
                                    above, span)
                            .c_str()),
      hcsl::ValueError);

  // Below the span.
  const double below = std::floor(lo - 20.0);
  write_text(t.path / "below.json",
             patterns_json(fmt::format(R"({{ "min_nm": 300, "max_nm": {:g} }})", below)));
  pf = load_pattern_file(t.path / "below.json");
  CHECK_THROWS_WITH_AS(
      make_pattern_compilers(pf, model),
      doctest::Contains(fmt::format("band 300-{:g} nm passes no mirror", below).c_str()),
      hcsl::ValueError);

  // Overlapping the span's blue end by 20 nm: compiles, and its frames light mirrors.
  const double overlap = std::floor(lo + 20.0);
  write_text(t.path / "edge.json",
             patterns_json(fmt::format(R"({{ "min_nm": 300, "max_nm": {:g} }})", overlap)));
  pf = load_pattern_file(t.path / "edge.json");
  const auto compilers = make_pattern_compilers(pf, model);
  REQUIRE(compilers.size() == 2);
  CHECK(compilers[1]->passes_light());
  const DmdFrame frame = compilers[1]->compile(std::vector<std::uint8_t>(16, 1));
  double lit = 0.0;
  for (float v : frame.value) lit += v;
  CHECK(lit > 0.0);
}
