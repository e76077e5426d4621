// Small Scene helpers.
#include "cgpipe/scene/scene.hpp"

namespace cgpipe::scene {

const char* object_kind_name(ObjectKind k) {
  switch (k) {
    case ObjectKind::Mesh: return "mesh";
    case ObjectKind::Sphere: return "sphere";
    case ObjectKind::Plane: return "plane";
    case ObjectKind::Box: return "box";
    case ObjectKind::Cylinder: return "cylinder";
    case ObjectKind::Torus: return "torus";
    case ObjectKind::Csg: return "csg";
  }
  return "?";
}

int Scene::find_material(const std::string& name) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return int(i);
  return -1;
}

}  // namespace cgpipe::scene
