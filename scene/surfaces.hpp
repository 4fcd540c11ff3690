// Surfaces of a scene (the "surfaces" key, docs/scene-format.md): triangle meshes from OBJ/PLY
// files and analytic boxes and rectangles (planes), each placed by a pose (scene/rig_file.hpp)
// and made of one material:
//   lambertian:  an opaque diffuse reflector of albedo rho in [0, 1] (a background board, a
//                sample holder): radiance L = rho / pi * E cos(theta_i) under irradiance E
//                arriving at incidence theta_i (twin/ray_march.hpp). rho is grey ("albedo") or
//                a spectrum rho(lambda) ("albedo_spectrum", needs projector.design): pattern set
//                j then sees the band-effective albedo, photon-weighted over its band,
//                  rho_j = int N_j(lambda) rho(lambda) dlambda / int N_j(lambda) dlambda,
//                N_j the set's mean lit-stripe photon spectrum (the weight the materials'
//                band-effective coefficients use, scene/scene_file.cpp);
//   thin-glass:  a plane-parallel glass wall of thickness t (mm) and refractive index n >= 1,
//                centred on the surface (a cuvette or tank wall, twin/surface_optics.hpp). A
//                named glass (optics/glass.hpp) without "wavelength_nm" under a projector
//                design has, per pattern set, its index at the band's effective wavelength
//                  lambda_j = int lambda N_j(lambda) dlambda / int N_j(lambda) dlambda
//                (dispersion within a band is not modelled); without a design, or with
//                "wavelength_nm", one index (the d line, 587.6 nm, unless stated).
// Boxes are centred on their pose's origin (size_mm along the local axes) and may leave faces
// open ("open_faces": ["+z"] for a tank without a lid); planes are the rectangle
// |x| <= w/2, |y| <= h/2 of the local z = 0 plane. Every surface becomes triangles in world mm,
// all in one Embree scene (geometry/triangle_scene.hpp), mesh index = surface index.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "geometry/triangle_scene.hpp"
#include "optics/spectrum.hpp"

namespace hcsl::scene {

enum class SurfaceMaterialType { lambertian, thin_glass };
const char* to_string(SurfaceMaterialType t);
SurfaceMaterialType surface_material_type_from_string(const std::string& text);  // ValueError

struct SurfaceMaterial {
  SurfaceMaterialType type = SurfaceMaterialType::lambertian;
  double albedo = 0.0;  // lambertian, grey (with albedo_spectrum: its value at 587.6 nm)
  // Lambertian: rho(lambda) in [0, 1] (0 outside the table); empty = grey.
  optics::SampledSpectrum albedo_spectrum;
  double thickness_mm = 0.0;      // thin-glass
  double refractive_index = 1.0;  // thin-glass (a named glass: at wavelength_nm or 587.6 nm)
  // Thin-glass given by "glass" without "wavelength_nm": the glass's name (the index follows
  // each set's band under a projector design); empty otherwise.
  std::string glass;
  // Per pattern set (the projector's order), set by the scene loader under a projector design:
  // the band-effective albedo (albedo_spectrum) and the index at the band's effective
  // wavelength (glass). Empty = albedo / refractive_index for every set.
  std::vector<double> albedo_per_set;
  std::vector<double> refractive_index_per_set;
};

struct Surface {
  std::string name;
  std::string shape;  // "box", "plane" or the mesh file as written in the scene
  SurfaceMaterial material;
  geometry::TriangleMesh mesh;  // world mm
};

struct Surfaces {
  std::vector<Surface> list;
  std::shared_ptr<const geometry::TriangleScene> scene;  // null when the list is empty
  bool empty() const { return list.empty(); }
};

// Whether some surface's optics differ per pattern set (albedo_per_set or
// refractive_index_per_set set), and whether some glass wall's index does.
bool has_per_set_optics(const Surfaces& surfaces);
bool has_per_set_glass(const Surfaces& surfaces);
// The surfaces as pattern set `set` sees them: albedo and refractive_index replaced by their
// per-set values where given (the Embree scene is shared, not rebuilt).
Surfaces surfaces_for_set(const Surfaces& surfaces, std::size_t set);

// Builds the Embree scene of `list` (one per simulation: every integrator call shares it).
Surfaces make_surfaces(std::vector<Surface> list);

// Parses the "surfaces" array (mesh files relative to `base`). Errors name the file, the key
// path and what was expected: a missing or malformed mesh file, a non-finite vertex, a
// zero-area triangle, an index below 1, a non-positive size or thickness.
Surfaces parse_surfaces(const ConfigNode& array, const std::filesystem::path& base);

// Index of the first closed surface that encloses `point` (an odd number of crossings along
// each of three independent directions), or -1.
int enclosing_surface(const Surfaces& surfaces, const geometry::Vec3& point);

// The triangles of an analytic box (centred at the origin, faces named "+x", "-x", ... left out
// when listed in `open_faces`) and of a w x h rectangle in the z = 0 plane (normal +z).
geometry::TriangleMesh box_mesh(const geometry::Vec3& size_mm,
                                const std::vector<std::string>& open_faces = {});
geometry::TriangleMesh rectangle_mesh(double width_mm, double height_mm);
// The mesh with every vertex mapped by `pose` after scaling by `scale`.
geometry::TriangleMesh transformed(const geometry::TriangleMesh& mesh,
                                   const geometry::RigidTransform& pose, double scale = 1.0);

}  // namespace hcsl::scene
