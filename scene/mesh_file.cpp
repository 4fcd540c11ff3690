#include "scene/mesh_file.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <cmath>
#include <string>
#include <system_error>

#include "core/errors.hpp"

namespace hcsl::scene {

namespace fs = std::filesystem;

void validate_mesh(const geometry::TriangleMesh& mesh) {
  if (mesh.triangles.empty()) throw ValueError("the mesh has no triangles");
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const glm::dvec3 v(mesh.vertices[i]);
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw ValueError("vertex " + std::to_string(i) + " is not finite (NaN or infinity)");
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  const double diagonal2 = glm::dot(hi - lo, hi - lo);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (tri.x >= mesh.vertices.size() || tri.y >= mesh.vertices.size() ||
        tri.z >= mesh.vertices.size())
      throw ValueError("triangle " + std::to_string(t) + " indexes a missing vertex");
    const glm::dvec3 a(mesh.vertices[tri.x]), b(mesh.vertices[tri.y]), c(mesh.vertices[tri.z]);
    const double twice_area = glm::length(glm::cross(b - a, c - a));
    if (!(twice_area > 1e-12 * diagonal2))
      throw ValueError("triangle " + std::to_string(t) + " has zero area (vertices " +
                       std::to_string(tri.x) + ", " + std::to_string(tri.y) + ", " +
                       std::to_string(tri.z) + ")");
  }
}

geometry::TriangleMesh read_mesh_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw IoError(path.string(), fs::exists(path, ec) ? "not a regular file" : "no such file");
  const std::string ext = path.extension().string();
  if (ext != ".obj" && ext != ".OBJ" && ext != ".ply" && ext != ".PLY")
    throw IoError(path.string(), "expected a .obj or .ply mesh file");
  Assimp::Importer importer;
  // Triangulate only: degenerate or invalid triangles must reach validate_mesh, not be dropped.
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw IoError(path.string(), std::string("cannot read the mesh: ") + importer.GetErrorString());
  geometry::TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* in = scene->mMeshes[m];
    const auto base = static_cast<unsigned>(mesh.vertices.size());
    for (unsigned v = 0; v < in->mNumVertices; ++v)
      mesh.vertices.emplace_back(in->mVertices[v].x, in->mVertices[v].y, in->mVertices[v].z);
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      const aiFace& face = in->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      mesh.triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[1],
                                  base + face.mIndices[2]);
    }
  }
  try {
    validate_mesh(mesh);
  } catch (const ValueError& e) {
    throw ValueError(path.string() + ": " + e.what());
  }
  return mesh;
}

}  // namespace hcsl::scene
