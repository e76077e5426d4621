// Format dispatch by extension, and whole-file reading/writing.
#include "cgpipe/mesh/mesh_io.hpp"

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"

namespace cgpipe::mesh {

MeshFormat format_from_path(const std::string& path) {
  std::string ext = file_extension(path);
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "stl") return MeshFormat::Stl;
  if (ext == "off") return MeshFormat::Off;
  if (ext == "gltf") return MeshFormat::Gltf;
  if (ext == "glb") return MeshFormat::Glb;
  throw Error(ext.empty() ? "no file extension to tell the mesh format (obj, ply, stl, off, gltf, glb)"
                          : fmt::format("unknown mesh format '.{}' (obj, ply, stl, off, gltf, glb)", ext),
              path);
}

const char* format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::Obj: return "OBJ";
    case MeshFormat::Ply: return "PLY";
    case MeshFormat::Stl: return "STL";
    case MeshFormat::Off: return "OFF";
    case MeshFormat::Gltf: return "glTF";
    case MeshFormat::Glb: return "GLB";
  }
  return "?";
}

IndexedMesh read_mesh_memory(std::string_view data, MeshFormat format) {
  switch (format) {
    case MeshFormat::Obj: return read_obj(data);
    case MeshFormat::Ply: return read_ply(data);
    case MeshFormat::Stl: return read_stl(data);
    case MeshFormat::Off: return read_off(data);
    case MeshFormat::Gltf:
    case MeshFormat::Glb: return read_gltf(data);
  }
  fail("bad mesh format");
}

std::string write_mesh_memory(const IndexedMesh& mesh, MeshFormat format, const WriteOptions& opt) {
  switch (format) {
    case MeshFormat::Obj: return write_obj(mesh);
    case MeshFormat::Ply: return write_ply(mesh, opt);
    case MeshFormat::Stl: return write_stl(mesh, opt);
    case MeshFormat::Off: return write_off(mesh);
    case MeshFormat::Gltf: return write_gltf(mesh, false);
    case MeshFormat::Glb: return write_gltf(mesh, true);
  }
  fail("bad mesh format");
}

IndexedMesh read_mesh(const std::string& path) {
  MeshFormat f = format_from_path(path);
  std::string data = read_file(path);
  try {
    // (Constructed, not assigned: GCC 12 gives a false -Wrestrict on `dir = "."`.)
    const std::string parent = parent_directory(path);
    const std::string dir = parent.empty() ? std::string(".") : parent;
    IndexedMesh m;
    if (f == MeshFormat::Obj)
      m = read_obj(data, {.base_dir = dir});
    else if (f == MeshFormat::Gltf || f == MeshFormat::Glb)
      m = read_gltf(data, {.base_dir = dir});
    else
      m = read_mesh_memory(data, f);
    return m;
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

void write_mesh(const std::string& path, const IndexedMesh& mesh, const WriteOptions& opt) {
  MeshFormat f = format_from_path(path);
  try {
    mesh.check();
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
  if (f == MeshFormat::Obj && !mesh.materials.empty()) {
    // NAME.obj -> NAME.mtl beside it.
    std::string base = path.substr(0, path.size() - 4);
    std::string mtl_path = base + ".mtl";
    size_t slash = mtl_path.find_last_of('/');
    std::string mtl_name = slash == std::string::npos ? mtl_path : mtl_path.substr(slash + 1);
    std::string obj = write_obj(mesh, mtl_name);
    write_file_atomic(mtl_path, write_mtl(mesh));
    write_file_atomic(path, obj);
    return;
  }
  write_file_atomic(path, write_mesh_memory(mesh, f, opt));
}

}  // namespace cgpipe::mesh
