// The thesis' hyperspectral experiment end to end (scenes/thesis/red-cyan-planes-32.json): the
// > 610 nm set reconstructs the red plane and the < 570 nm set the cyan one, from the same
// capture; noise-free and dilute so the check is on the separation, not on attenuation.
// Truth per set: sum over materials of density x scattering_per_mm x the set's factor x h
// (capture pattern_sets[].scattering_factors).
#include <doctest/doctest.h>

#include <string>

#include "core/capture.hpp"
#include "recon/output.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using hcsl::recon::Matrix;

TEST_CASE("spectral sets: each band reconstructs its own object") {
  test::TempDir dir;
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  scene::Scene sc =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/red-cyan-planes-32.json", o);
  twin::SimulatedFrames frames = twin::simulate_frames(sc);
  twin::write_simulated_capture(sc, frames, dir.path / "capture", false);
  Capture capture = read_capture(dir.path / "capture");
  recon::ReconstructOptions per_set;  // the capture carries responses: unmixed by default
  per_set.unmix = false;
  recon::Reconstruction r = recon::reconstruct_capture(capture, per_set);
  REQUIRE(r.sets.size() == 2);
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& factors = capture.pattern_sets[s].scattering_factors;
    REQUIRE(factors.size() == 2);
    // Truth of this set from the capture's side information alone.
    Matrix truth = recon::from_grid(sc.volume.materials[0].density) * (0.06 * factors[0]) +
                   recon::from_grid(sc.volume.materials[1].density) * (0.06 * factors[1]);
    Matrix x = recon::from_grid(r.sets[s].scattering_depth);
    CAPTURE(s);
    CHECK((x - truth).norm() / truth.norm() < 1e-3);
    // The set's own object carries > 15x the other's scattering depth.
    Matrix own = recon::from_grid(sc.volume.materials[s].density);
    Matrix other = recon::from_grid(sc.volume.materials[1 - s].density);
    const double on_own = (x.array() * own.array()).sum(),
                 on_other = (x.array() * other.array()).sum();
    CHECK(on_own > 15.0 * on_other);
  }
}
