// Mesh file formats (SPEC section 6): Wavefront OBJ + MTL, Stanford PLY (ASCII, binary
// little/big endian), STL (ASCII/binary), OFF (with C/N/ST/4 prefixes), glTF 2.0 / GLB.
// Every reader has a from-memory entry point (used by the fuzz targets); errors are
// cgpipe::Error with the line where the format has lines (the file is added by read_mesh).
// Readers never allocate more than the input size can justify.
#pragma once

#include <string>
#include <string_view>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh {

enum class MeshFormat : uint8_t { Obj, Ply, Stl, Off, Gltf, Glb };

// By extension (obj, ply, stl, off, gltf, glb; case-insensitive); throws Error otherwise.
MeshFormat format_from_path(const std::string& path);
const char* format_name(MeshFormat f);

struct WriteOptions {
  bool binary = false;  // PLY: binary little endian; STL: binary. Ignored by OBJ/OFF/glTF.
};

// Reads any supported file, chosen by extension. OBJ's mtllib and glTF's external buffers
// are resolved relative to the file.
IndexedMesh read_mesh(const std::string& path);
// Writes atomically (SPEC section 2). OBJ with materials also writes NAME.mtl beside it.
void write_mesh(const std::string& path, const IndexedMesh& mesh, const WriteOptions& opt = {});

// ---- per format, from memory -------------------------------------------------------
struct ObjReadOptions {
  // Directory against which `mtllib` names are resolved; empty = mtllib is ignored
  // (material names from usemtl are still kept, with default values).
  std::string base_dir;
  // Used instead of any mtllib file when not empty.
  std::string mtl_text;
};
IndexedMesh read_obj(std::string_view text, const ObjReadOptions& opt = {});
// `mtl_name` is written as the mtllib line when the mesh has materials.
std::string write_obj(const IndexedMesh& mesh, const std::string& mtl_name = "");
std::string write_mtl(const IndexedMesh& mesh);

IndexedMesh read_ply(std::string_view data);
std::string write_ply(const IndexedMesh& mesh, const WriteOptions& opt = {});

// Binary when the size equals 84 + 50 * (triangle count in the header), or when the file
// does not begin with "solid"; vertices are welded exactly. STL normals are not kept (they
// follow from the geometry; the writer computes them).
IndexedMesh read_stl(std::string_view data);
std::string write_stl(const IndexedMesh& mesh, const WriteOptions& opt = {});

IndexedMesh read_off(std::string_view text);
std::string write_off(const IndexedMesh& mesh);

struct GltfReadOptions {
  // Directory for external buffer URIs; empty = only embedded (data URI / GLB) buffers.
  std::string base_dir;
};
// glTF JSON or GLB (told apart by the "glTF" magic).
IndexedMesh read_gltf(std::string_view data, const GltfReadOptions& opt = {});
// One mesh, embedded buffers (base64 data URI for JSON, binary chunk for GLB).
std::string write_gltf(const IndexedMesh& mesh, bool binary);

IndexedMesh read_mesh_memory(std::string_view data, MeshFormat format);
std::string write_mesh_memory(const IndexedMesh& mesh, MeshFormat format,
                              const WriteOptions& opt = {});

}  // namespace cgpipe::mesh
