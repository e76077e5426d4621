// The JSON scene loader of SPEC.md section 3 (strict: unknown keys and wrong types are
// cgpipe::Error naming the key and line; paths relative to the scene file), `--set KEY=VALUE`
// overrides, direct mesh scenes with an automatic camera, and the built-in showcase.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "cgpipe/core/json.hpp"
#include "cgpipe/scene/scene.hpp"

namespace cgpipe::scene {

// Loads a scene file. `overrides` are "KEY=VALUE" strings (SPEC's --set): KEY is a dotted
// path into the document (object keys, array indices: "render.shading",
// "lights.1.color", "materials.clay.kd", "objects.0.transform"); VALUE is parsed as JSON
// when it parses, else taken as a string. They are applied in order to the JSON before it is
// read, creating missing objects on the way; a KEY the scene format does not know is an
// error naming it. Objects of later issues (bezier_patches, sweep, subdivision, csg,
// voxels, points) are an error naming the type and line (they need the geometry module).
// All errors are cgpipe::Error with the scene file (or the referenced file) and the line.
Scene load_scene(const std::string& path, std::span<const std::string> overrides = {});

struct LoadOptions {
  // Path used in messages and to resolve relative references ("" = current directory).
  std::string path;
  // When false, any reference to another file (mesh, texture, cube face) is an error
  // (used by the fuzz target: a scene from bytes touches no file).
  bool allow_files = true;
};
// The same from JSON text in memory.
Scene load_scene_text(std::string_view text, const LoadOptions& opt,
                      std::span<const std::string> overrides = {});
// The same from a parsed document (overrides already applied).
Scene load_scene_json(const json::Value& doc, const LoadOptions& opt);

// Applies one "KEY=VALUE" override to a scene document (as load_scene does); throws
// cgpipe::Error for a malformed override, an index out of range, or a path through a
// non-container.
void apply_override(json::Value& doc, std::string_view key_equals_value);

// A scene for a mesh file (OBJ/PLY/STL/OFF/glTF/GLB): the mesh with its MTL materials or
// the default material, ambient light 0.15 plus a white key light (front-right-above) and a
// dimmer fill light (left), Phong shading, and a perspective camera (fov_y 45) looking at
// the bounding box's center from the direction (1, 0.7, 1.6) (front-right-above) at the
// distance where the bounding sphere fits the smaller field of view, near/far around it.
// `overrides` apply as for load_scene (e.g. "render.shading=flat"). Throws for a mesh
// without faces.
Scene scene_from_mesh(const std::string& path, std::span<const std::string> overrides = {});

// The built-in showcase (`cgpipe render` without a scene; needs no file): a sphere, a
// torus, a box and a cylinder on a checkered plane (procedural checker, trilinear, repeat),
// a textured box, an ambient, a directional, a point light with attenuation and a spot
// light; Phong shading, Blinn-Phong reflection, 800x600.
Scene showcase_scene(std::span<const std::string> overrides = {});
// Its document, for reading or editing (the checker texture is the built-in name
// kShowcaseChecker, known only to showcase scenes).
json::Value showcase_document();
inline constexpr const char* kShowcaseChecker = "<showcase-checker>";
inline constexpr const char* kShowcaseBricks = "<showcase-bricks>";  // the textured box

// Scene file extension test: ".json" is a scene, a mesh extension a mesh (render's choice).
bool is_scene_file(const std::string& path);

}  // namespace cgpipe::scene
