// Triangle meshes from files: Wavefront OBJ and Stanford PLY (ASCII or binary), read with the
// Open Asset Import Library (assimp, Debian libassimp-dev). Polygons are triangulated and all
// meshes of the file are merged into one; no units are implied (the scene multiplies by its
// scale). The file must hold at least one triangle; every vertex must be finite and every
// triangle must have a non-zero area (twice its area |(v1 - v0) x (v2 - v0)| > 1e-12 times the
// square of the mesh's bounding-box diagonal): a degenerate triangle has no normal to light.
#pragma once

#include <filesystem>

#include "geometry/triangle_scene.hpp"

namespace hcsl::scene {

// Throws IoError (missing or unreadable file, or a format assimp cannot parse: the message says
// which) or ValueError (no triangles, a non-finite vertex, a zero-area triangle: names the
// vertex or triangle index).
geometry::TriangleMesh read_mesh_file(const std::filesystem::path& path);

// The same checks for a mesh built in memory (ValueError).
void validate_mesh(const geometry::TriangleMesh& mesh);

}  // namespace hcsl::scene
