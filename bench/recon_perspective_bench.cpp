// Reconstruction of a calibrated (v2) capture through the light-transport operator
// (recon/light_transport.hpp): operator build time, entries and memory, FISTA NNLS iterations,
// seconds per iteration, peak resident memory, and the relative L2 error against the truth.
// The twin simulates at the scene's subpixel_samples (or --twin-samples), dilute and
// noise-free; recon builds its operator with --footprint (frustum, the default, or
// point-samples at --recon-samples S, default 1). --compare also reconstructs with the other
// model (point-samples at --recon-samples) and prints the ratios of error and cost;
// --gap-table prints the model gap of point-samples S = 1, 2, 4, 8, 16 and of frustum on the
// same frames (build time, entries, memory) before the reconstruction.
//   recon_perspective_bench [scene.json] [--twin-samples S] [--footprint frustum|point-samples]
//     [--recon-samples S] [--compare] [--gap-table] [--iterations N]
//     [--solver l1|nnls|ls|tv3d|l1-constrained]
//     [--distance D] [--only-camera-perspective] [--irradiance-scale k] [--no-solve]
//     [--build-only] [--whiten none|full|mean] [--noisy-whiten none|full|mean]
//     [--no-working-set] [--screen s] [--stage-gaps G G_final] [--lambda-ratio r] [--legacy-l1]
//     [--power-every-working-set] [--baseline] [--aligned-reference SCENE] [--reference-only]
//     [--ball-sigmas z] [--cold-start]
// The L1 options (recon/calibrated_reconstruction.hpp CalibratedL1Options): --legacy-l1 runs the
// solver before working sets (no working sets, stage gaps 1e-3, codes unwhitened); --baseline
// runs it after the chosen one on the same capture and prints the ratios; with --solver
// l1-constrained, --baseline runs the penalised l1 after it instead; --ball-sigmas sets its
// balls' noise quantile (default 3), --cold-start starts it from 0 instead of the l1 solution.
// --aligned-reference SCENE (with --irradiance-scale): the same volume in the aligned layout at
// the same measurement SNR, reconstructed by the aligned default, and the error ratio;
// --reference-only skips the perspective solve (only the aligned reference at its SNR).
// --build-only skips the twin: both operators of the scene's rig, build time, memory and the
// seconds of one apply + adjoint (the 256^3 scaling).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/median_seconds.hpp"
#include "core/capture.hpp"
#include "geometry/capture_rig.hpp"
#include "recon/calibrated_reconstruction.hpp"
#include "recon/light_transport.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

int main(int argc, char** argv) {
  std::string scene_file = "scenes/bench/perspective-two-planes-128.json";
  int twin_samples = 0, recon_samples = 1, iterations = 5000;
  double distance_mm = 0.0, irradiance_scale = 0.0;
  bool only_camera = false, compare = false, gap_table = false, solve_volume = true,
       build_only = false;
  recon::FootprintModel footprint = recon::FootprintModel::frustum;
  recon::Solver solver = recon::Solver::kNonnegL1;
  recon::CalibratedL1Options l1;
  bool baseline = false, reference_only = false;
  std::string aligned_scene;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--twin-samples" && a + 1 < argc)
      twin_samples = std::atoi(argv[++a]);
    else if (arg == "--recon-samples" && a + 1 < argc)
      recon_samples = std::atoi(argv[++a]);
    else if (arg == "--iterations" && a + 1 < argc)
      iterations = std::atoi(argv[++a]);
    else if (arg == "--solver" && a + 1 < argc)
      solver = recon::solver_from_string(argv[++a]);
    else if (arg == "--distance" && a + 1 < argc)
      distance_mm = std::atof(argv[++a]);
    else if (arg == "--footprint" && a + 1 < argc)
      footprint = recon::footprint_model_from_string(argv[++a]);
    else if (arg == "--whiten" && a + 1 < argc)
      l1.noise_free_whitening = recon::code_whitening_mode_from_string(argv[++a]);
    else if (arg == "--noisy-whiten" && a + 1 < argc)
      l1.noisy_whitening = recon::code_whitening_mode_from_string(argv[++a]);
    else if (arg == "--lambda-ratio" && a + 1 < argc)
      l1.l1.noise_free_lambda_ratio = std::atof(argv[++a]);
    else if (arg == "--ball-sigmas" && a + 1 < argc)
      l1.ball_quantile_sigmas = std::atof(argv[++a]);
    else if (arg == "--cold-start")
      l1.constrained_warm_start = false;
    else if (arg == "--power-every-working-set")
      l1.l1.power_every_working_set = true;
    else if (arg == "--no-working-set")
      l1.l1.working_set = false;
    else if (arg == "--screen" && a + 1 < argc)
      l1.l1.working_set_screen = std::atof(argv[++a]);
    else if (arg == "--stage-gaps" && a + 2 < argc) {
      l1.l1.stage_gap = std::atof(argv[++a]);
      l1.l1.final_stage_gap = std::atof(argv[++a]);
    } else if (arg == "--legacy-l1")
      l1 = {recon::VolumeL1Options::legacy(), recon::CodeWhiteningMode::none,
            recon::CodeWhiteningMode::none};
    else if (arg == "--aligned-reference" && a + 1 < argc)
      aligned_scene = argv[++a];
    else if (arg == "--reference-only")
      reference_only = true;
    else if (arg == "--baseline")
      baseline = true;
    else if (arg == "--compare")
      compare = true;
    else if (arg == "--gap-table")
      gap_table = true;
    else if (arg == "--no-solve")
      solve_volume = false;
    else if (arg == "--build-only")
      build_only = true;
    else if (arg == "--only-camera-perspective")
      only_camera = true;
    else if (arg == "--irradiance-scale" && a + 1 < argc)
      irradiance_scale = std::atof(argv[++a]);
    else
      scene_file = arg;
  }
  scene::SceneOverrides overrides;
  overrides.noise = false;
  overrides.attenuation = false;
  scene::Scene s = scene::load_scene(scene_file, overrides);
  if (twin_samples > 0) s.simulation.subpixel_samples = twin_samples;
  if (only_camera) {
    // The aligned layout except for the camera: volume unturned at the origin, the aligned
    // collimated projector; the pinhole camera keeps its pixels and looks along the aligned
    // camera's axis (so only the perspective differs from the orthographic model).
    const geometry::Rig aligned =
        geometry::aligned_rig(s.volume.voxels, s.volume.voxel_size_mm, s.projector.stripes,
                              s.rig.camera.width_px / s.volume.voxels[1], 1e-3);
    s.rig.volume = aligned.volume;
    s.rig.projector = aligned.projector;
    const geometry::Vec3 centre = aligned.volume.pose.point(
        0.5 * s.volume.voxel_size_mm *
        geometry::Vec3(s.volume.voxels[0], s.volume.voxels[1], s.volume.voxels[2]));
    const geometry::Vec3 axis = aligned.camera.pose.vector({0, 0, 1});
    const geometry::Vec3 down = aligned.camera.pose.vector({0, 1, 0});
    s.rig.camera.pose = geometry::look_at(centre - 300.0 * axis, centre, -down);
  }
  if (distance_mm > 0) {
    const geometry::Vec3 centre = s.rig.volume.pose.point(
        0.5 * s.rig.volume.voxel_size_mm *
        geometry::Vec3(s.volume.voxels[0], s.volume.voxels[1], s.volume.voxels[2]));
    const geometry::Vec3 axis = s.rig.camera.pose.vector({0, 0, 1});
    const geometry::Vec3 down = s.rig.camera.pose.vector({0, 1, 0});
    const double before = glm::length(centre - s.rig.camera.pose.translation);
    s.rig.camera.pose = geometry::look_at(centre - distance_mm * axis, centre, -down);
    s.rig.camera.focal_length_mm *= distance_mm / before;
    if (only_camera)  // the superpixels tile the volume's face at its centre, as the aligned
                      // operator assumes (pixel footprint = voxel / binning there)
      s.rig.camera.focal_length_mm = s.rig.camera.width_px * s.rig.camera.pixel_pitch_um * 1e-3 *
                                     distance_mm / (s.volume.voxels[1] * s.volume.voxel_size_mm);
  }
  if (build_only) {
    // No twin: the operator of the scene's rig, frustum and point samples at --recon-samples,
    // built and applied (one apply + one adjoint: the cost of a FISTA iteration) in one run.
    std::printf("scene %s: %d x %d x %d voxels, %d x %d superpixels, %d stripes, M = %d\n",
                s.name.c_str(), s.volume.voxels[0], s.volume.voxels[1], s.volume.voxels[2],
                s.rig.camera.superpixel_columns(), s.rig.camera.superpixel_rows(),
                s.rig.projector.stripes,
                static_cast<int>(s.projector.pattern_sets.at(0).codes.size()));
    const auto& codes = s.projector.pattern_sets.at(0).codes;
    double seconds[2] = {0, 0}, product[2] = {0, 0};
    for (int model = 0; model < 2; ++model) {
      recon::LightTransportOptions lt;
      lt.footprint =
          model == 0 ? recon::FootprintModel::frustum : recon::FootprintModel::point_samples;
      lt.subpixel_samples = recon_samples;
      recon::LightTransportStats st;
      const recon::LightTransportOperator a(recon::LightTransport::build(s.rig, lt, &st), codes);
      const recon::Vector x = recon::Vector::Ones(a.voxels());
      recon::Vector y, z;
      a.apply(x, y);
      const double apply_s = bench::median_seconds(7, [&] { a.apply(x, y); });
      const double adjoint_s = bench::median_seconds(7, [&] { a.adjoint(y, z); });
      product[model] = apply_s + adjoint_s;
      std::printf("  medians of 7: apply %.4f s, adjoint %.4f s\n", apply_s, adjoint_s);
      seconds[model] = st.build_seconds;
      rusage usage{};
      getrusage(RUSAGE_SELF, &usage);
      std::printf(
          "%s: build %.2f s, %llu entries, %llu runs, %.1f MiB held (estimate %.1f MiB), apply + "
          "adjoint %.4f s (medians), peak resident so far %.1f MiB\n",
          model == 0 ? "frustum" : ("point-samples S = " + std::to_string(recon_samples)).c_str(),
          st.build_seconds, static_cast<unsigned long long>(st.entries),
          static_cast<unsigned long long>(st.runs),
          static_cast<double>(st.memory_bytes) / 1048576.0, st.estimated_bytes / 1048576.0,
          product[model], static_cast<double>(usage.ru_maxrss) / 1024.0);
      std::fflush(stdout);
    }
    std::printf("ratio frustum / point-samples S = %d: build %.3g, apply + adjoint %.3g\n",
                recon_samples, seconds[0] / seconds[1], product[0] / product[1]);
    return 0;
  }
  const std::filesystem::path clean_dir =
      std::filesystem::temp_directory_path() /
      ("hcsl-perspective-bench-clean-" + std::to_string(::getpid()));
  if (irradiance_scale > 0) {
    s.projector.stripe_irradiance_photons_per_s_mm2 *= irradiance_scale;
    twin::write_simulated_capture(s, twin::simulate_frames(s), clean_dir, true);
    s.camera.noise = true;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const twin::SimulatedFrames sim = twin::simulate_frames(s);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("hcsl-perspective-bench-" + std::to_string(::getpid()));
  twin::write_simulated_capture(s, sim, dir, true);
  const double simulate_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Capture capture = read_capture(dir);
  double snr_db = INFINITY;
  if (irradiance_scale > 0) {
    const std::string name = capture.pattern_sets.at(0).name;
    const recon::Matrix noisy = recon::load_calibrated_measurements(capture, name).y;
    const recon::Matrix clean =
        recon::load_calibrated_measurements(read_capture(clean_dir), name).y;
    snr_db = 20.0 * std::log10(clean.norm() / (noisy - clean).norm());
    std::filesystem::remove_all(clean_dir);
  }
  // The model gap: recon's operator applied to the true scattering depth against the frames.
  const auto& ps0 = capture.pattern_sets.at(0);
  const recon::Matrix y_frames = recon::load_calibrated_measurements(capture, ps0.name).y;
  auto model_gap = [&](const recon::LightTransportOptions& lt, recon::LightTransportStats* st) {
    const recon::LightTransportOperator a(
        recon::LightTransport::build(geometry::rig_from_capture(capture.geometry, ps0.stripes), lt,
                                     st),
        ps0.codes, ps0.stripe_irradiance_relative);
    const auto& d = s.volume.materials[0].density.values;
    const double to_depth =
        s.volume.materials[0].material.scattering_per_mm * s.volume.voxel_size_mm;
    recon::Vector x(static_cast<Eigen::Index>(d.size())), ax;
    for (std::size_t v = 0; v < d.size(); ++v) x[static_cast<Eigen::Index>(v)] = d[v] * to_depth;
    a.apply(x, ax);
    return (ax - Eigen::Map<const recon::Vector>(y_frames.data(), y_frames.size())).norm() /
           y_frames.norm();
  };
  recon::LightTransportOptions transport;
  transport.footprint = footprint;
  transport.subpixel_samples = recon_samples;
  auto model_name = [](const recon::LightTransportOptions& lt) {
    return lt.footprint == recon::FootprintModel::frustum
               ? std::string("frustum")
               : "point-samples S = " + std::to_string(lt.subpixel_samples);
  };
  if (gap_table) {
    std::printf("model gap ||A x_true - y|| / ||y|| on twin S = %d frames (%s):\n",
                s.simulation.subpixel_samples, s.name.c_str());
    std::printf(
        "| operator | model gap | build s | entries | runs | MiB held "
        "|\n|---|---|---|---|---|---|\n");
    std::vector<recon::LightTransportOptions> rows;
    for (int S : {1, 2, 4, 8, 16}) {
      recon::LightTransportOptions lt;
      lt.footprint = recon::FootprintModel::point_samples;
      lt.subpixel_samples = S;
      rows.push_back(lt);
    }
    rows.push_back(recon::LightTransportOptions{});
    for (const auto& lt : rows) {
      recon::LightTransportStats st;
      const double gap = model_gap(lt, &st);
      std::printf("| %s | %.3g | %.2f | %llu | %llu | %.1f |\n", model_name(lt).c_str(), gap,
                  st.build_seconds, static_cast<unsigned long long>(st.entries),
                  static_cast<unsigned long long>(st.runs),
                  static_cast<double>(st.memory_bytes) / 1048576.0);
      std::fflush(stdout);
    }
  }
  const double gap = irradiance_scale <= 0 ? model_gap(transport, nullptr) : 0.0;
  if (!solve_volume) {
    std::filesystem::remove_all(dir);
    return 0;
  }
  recon::ReconstructOptions options;
  options.solver = solver;
  options.attenuation_correction = false;
  recon::SolveOptions solve;
  solve.tolerance = recon::default_tolerance(options.solver);
  solve.max_iterations = iterations;
  const std::string set = capture.pattern_sets.at(0).name;
  const auto& truth = s.volume.materials[0].density.values;
  auto relative_error = [&](const std::vector<float>& got) {
    double diff = 0.0, norm = 0.0;
    for (std::size_t v = 0; v < truth.size(); ++v) {
      diff += (static_cast<double>(got[v]) - truth[v]) * (static_cast<double>(got[v]) - truth[v]);
      norm += static_cast<double>(truth[v]) * truth[v];
    }
    return std::sqrt(diff / norm);
  };
  std::printf("scene %s: %d x %d x %d voxels, %d patterns, twin S = %d\n", s.name.c_str(),
              s.volume.voxels[0], s.volume.voxels[1], s.volume.voxels[2],
              static_cast<int>(capture.pattern_sets.at(0).codes.size()),
              s.simulation.subpixel_samples);
  std::printf("simulate + write %.2f s\n", simulate_s);
  if (distance_mm > 0) std::printf("camera distance %.1f mm\n", distance_mm);
  if (irradiance_scale > 0)
    std::printf("noisy camera, irradiance x %g: measurement SNR %.2f dB\n", irradiance_scale,
                snr_db);
  struct Run {
    double error = 0.0, total_s = 0.0, gap = 0.0;
    recon::LightTransportStats transport;
    recon::SolveReport solve;
  };
  auto reconstruct = [&](const recon::LightTransportOptions& lt, double model_gap_value,
                         const recon::CalibratedL1Options& l1_options) {
    const auto t1 = std::chrono::steady_clock::now();
    const recon::CalibratedSetResult r =
        recon::reconstruct_calibrated_set(capture, options, set, solve, lt, l1_options);
    Run out;
    out.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    out.error = relative_error(r.set.density.values);
    out.transport = r.transport;
    out.solve = r.report.solve;
    out.gap = model_gap_value;
    const auto& t = r.transport;
    const auto& solved = r.report.solve;
    std::printf("-- recon operator: %s\n", model_name(lt).c_str());
    if (irradiance_scale <= 0)
      std::printf("model gap ||A x_true - y|| / ||y|| = %.3g\n", model_gap_value);
    std::printf(
        "operator build %.2f s: %llu entries, %llu runs, %.1f MiB held (estimate %.1f MiB)\n",
        t.build_seconds, static_cast<unsigned long long>(t.entries),
        static_cast<unsigned long long>(t.runs), static_cast<double>(t.memory_bytes) / 1048576.0,
        t.estimated_bytes / 1048576.0);
    std::printf(
        "%s: %d iterations, %.2f s (%.4f s per iteration), stopping measure %.3g, lambda %.3g\n"
        "  stop: %s\n",
        solved.solver.c_str(), solved.iterations, solved.seconds,
        solved.seconds / std::max(1, solved.iterations), solved.stopping_measure, solved.lambda,
        solved.stop_reason.c_str());
    std::printf("load + build + solve %.2f s\n", out.total_s);
    std::printf("relative L2 error against the truth density %.4g (light-transport operator)\n",
                out.error);
    std::fflush(stdout);
    return out;
  };
  // --reference-only: no perspective solve (main_run stays empty), only the aligned reference.
  const Run main_run = reference_only ? Run{} : reconstruct(transport, gap, l1);
  if (baseline && solver == recon::Solver::kNonnegL1) {
    // The solver before working sets, relaxed stage gaps and code whitening, same operator.
    std::printf(
        "-- baseline: the legacy whole-volume L1 (no working sets, stage gaps 1e-3, "
        "codes unwhitened)\n");
    const recon::CalibratedL1Options legacy{recon::VolumeL1Options::legacy(),
                                            recon::CodeWhiteningMode::none,
                                            recon::CodeWhiteningMode::none};
    const Run b = reconstruct(transport, gap, legacy);
    std::printf(
        "ratio new / legacy L1: iterations %.3g, solve seconds %.3g, s per iteration %.3g, "
        "error %.3g\n",
        static_cast<double>(main_run.solve.iterations) / std::max(1, b.solve.iterations),
        main_run.solve.seconds / b.solve.seconds,
        (main_run.solve.seconds / std::max(1, main_run.solve.iterations)) /
            (b.solve.seconds / std::max(1, b.solve.iterations)),
        main_run.error / b.error);
  }
  if (baseline && solver == recon::Solver::kConstrainedL1) {
    // The penalised whole-volume L1 (one ball for the whole capture) on the same capture.
    std::printf("-- baseline: the penalised whole-volume L1 (l1)\n");
    options.solver = recon::Solver::kNonnegL1;
    solve.tolerance = recon::default_tolerance(options.solver);
    const Run b = reconstruct(transport, gap, l1);
    options.solver = solver;
    solve.tolerance = recon::default_tolerance(solver);
    std::printf(
        "ratio l1-constrained / l1: iterations %.3g, solve seconds %.3g, s per iteration %.3g, "
        "error %.3g\n",
        static_cast<double>(main_run.solve.iterations) / std::max(1, b.solve.iterations),
        main_run.solve.seconds / b.solve.seconds,
        (main_run.solve.seconds / std::max(1, main_run.solve.iterations)) /
            (b.solve.seconds / std::max(1, b.solve.iterations)),
        main_run.error / b.error);
  }
  if (compare) {
    recon::LightTransportOptions other = transport;
    other.footprint = transport.footprint == recon::FootprintModel::frustum
                          ? recon::FootprintModel::point_samples
                          : recon::FootprintModel::frustum;
    const double other_gap = irradiance_scale <= 0 ? model_gap(other, nullptr) : 0.0;
    const Run o = reconstruct(other, other_gap, l1);
    std::printf(
        "ratio %s / %s: error %.3g, model gap %.3g, build time %.3g, entries %.3g, memory %.3g, "
        "s per iteration %.3g, load + build + solve %.3g\n",
        model_name(transport).c_str(), model_name(other).c_str(), main_run.error / o.error,
        irradiance_scale <= 0 ? main_run.gap / o.gap : 0.0,
        main_run.transport.build_seconds / o.transport.build_seconds,
        static_cast<double>(main_run.transport.entries) / static_cast<double>(o.transport.entries),
        static_cast<double>(main_run.transport.memory_bytes) /
            static_cast<double>(o.transport.memory_bytes),
        (main_run.solve.seconds / std::max(1, main_run.solve.iterations)) /
            (o.solve.seconds / std::max(1, o.solve.iterations)),
        main_run.total_s / o.total_s);
  }
  // The same frames under the orthographic (aligned) assumption, when the camera's superpixels
  // bin to the volume's ny x nz: per-row nonneg L1 with I (x) Phi, as for a v1 capture.
  const auto& g = capture.geometry;
  const auto n = g.volume_voxels;
  if (!reference_only && g.frame_width_px % n[1] == 0 && g.frame_height_px % n[2] == 0 &&
      g.frame_width_px / n[1] == g.frame_height_px / n[2]) {
    const auto t2 = std::chrono::steady_clock::now();
    Capture ortho = capture;
    const auto& ps = capture.pattern_sets.at(0);
    ortho.geometry = geometry::capture_geometry_from_rig(
        geometry::aligned_rig(n, g.voxel_size_mm, ps.stripes, g.frame_width_px / n[1], 1e-3));
    const recon::AlignedProblem p =
        recon::load_calibrated_measurements(ortho, set, options.preprocess);
    const recon::Matrix phi = recon::measurement_matrix(ps.codes, n[0]);
    recon::SolveOptions o = solve;
    o.epsilon = options.epsilon.value_or(p.noise_sigma * std::sqrt(p.patterns()));
    const recon::Matrix x = recon::solve_nonneg_l1(phi, p.y, o, nullptr, nullptr);
    scene::DenseGrid grid = recon::to_grid(x, n[0], n[1], n[2]);
    const double to_density =
        1.0 / (s.volume.materials[0].material.scattering_per_mm * g.voxel_size_mm);
    for (float& v : grid.values) v = static_cast<float>(v * to_density);
    const double aligned_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
    std::printf(
        "relative L2 error %.4g with the aligned (orthographic) operator, per-row nonneg L1, %.2f "
        "s\n",
        relative_error(grid.values), aligned_s);
  }
  if (!aligned_scene.empty() && irradiance_scale > 0) {
    // The fair noisy reference: the same volume in the aligned layout (an aligned scene file
    // with this scene's density), its irradiance scaled until its measurement SNR matches this
    // capture's (secant steps on log irradiance), reconstructed by the aligned default (per-row
    // nonneg L1 with the noise radius).
    scene::Scene base = scene::load_scene(aligned_scene, overrides);
    const auto& aligned_truth = base.volume.materials[0].density.values;
    auto run_aligned = [&](double k, double* error) {
      scene::Scene t = base;
      t.projector.stripe_irradiance_photons_per_s_mm2 *= k;
      const std::filesystem::path c = dir.string() + "-aligned-clean",
                                  noisy_dir = dir.string() + "-aligned";
      twin::write_simulated_capture(t, twin::simulate_frames(t), c, true);
      t.camera.noise = true;
      twin::write_simulated_capture(t, twin::simulate_frames(t), noisy_dir, true);
      const Capture noisy = read_capture(noisy_dir);
      const std::string name = noisy.pattern_sets.at(0).name;
      const recon::Matrix yn = recon::load_aligned_problem(noisy, name).y;
      const recon::Matrix yc = recon::load_aligned_problem(read_capture(c), name).y;
      const double snr = 20.0 * std::log10(yc.norm() / (yn - yc).norm());
      if (error) {
        recon::ReconstructOptions ao;
        ao.attenuation_correction = false;
        const recon::Reconstruction r = recon::reconstruct_capture(noisy, ao);
        double diff = 0.0, norm = 0.0;
        const auto& got = r.sets.at(0).density.values;
        for (std::size_t v = 0; v < aligned_truth.size(); ++v) {
          const double d = static_cast<double>(got[v]) - aligned_truth[v];
          diff += d * d;
          norm += static_cast<double>(aligned_truth[v]) * aligned_truth[v];
        }
        *error = std::sqrt(diff / norm);
      }
      std::filesystem::remove_all(c);
      std::filesystem::remove_all(noisy_dir);
      return snr;
    };
    // From the perspective capture's own factor, at most a decade per step (a first guess that
    // saturates the aligned camera - k = 1 at 128^3 - misleads the secant).
    double k = irradiance_scale, snr = run_aligned(k, nullptr);
    double slope = 10.0;  // dB per decade (shot noise)
    for (int step = 0; step < 8 && std::abs(snr - snr_db) > 0.05; ++step) {
      const double k_next = k * std::pow(10.0, std::clamp((snr_db - snr) / slope, -1.0, 1.0));
      const double snr_next = run_aligned(k_next, nullptr);
      if (std::abs(std::log10(k_next / k)) > 1e-6)
        slope = std::clamp((snr_next - snr) / std::log10(k_next / k), 3.0, 30.0);
      k = k_next;
      snr = snr_next;
    }
    double aligned_error = 0.0;
    snr = run_aligned(k, &aligned_error);
    std::printf(
        "aligned reference %s at irradiance x %.4g: measurement SNR %.2f dB, per-row nonneg L1 "
        "error %.4g; ratio perspective / aligned %.3g\n",
        base.name.c_str(), k, snr, aligned_error,
        reference_only ? NAN : main_run.error / aligned_error);
  }
  std::filesystem::remove_all(dir);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak resident %.1f MiB\n", static_cast<double>(usage.ru_maxrss) / 1024.0);
  return 0;
}
