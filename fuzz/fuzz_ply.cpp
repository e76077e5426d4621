// libFuzzer target: the PLY reader from memory. Expected failures are cgpipe::Error; any
// mesh that is returned must satisfy IndexedMesh::check() and survive mesh_info().
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    cgpipe::mesh::IndexedMesh m = cgpipe::mesh::read_ply(text);
    m.check();
    (void)cgpipe::mesh::mesh_info(m);
  } catch (const cgpipe::Error&) {
  }
  return 0;
}
