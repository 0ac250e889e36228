#include "pipescan/models/Gltf.hpp"

#include <tiny_gltf.h>

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::models {
namespace {

tinygltf::Value toValue(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      tinygltf::Value::Object o;
      for (const auto& [k, v] : j.items()) o[k] = toValue(v);
      return tinygltf::Value(std::move(o));
    }
    case nlohmann::json::value_t::array: {
      tinygltf::Value::Array a;
      for (const auto& v : j) a.push_back(toValue(v));
      return tinygltf::Value(std::move(a));
    }
    case nlohmann::json::value_t::string:
      return tinygltf::Value(j.get<std::string>());
    case nlohmann::json::value_t::boolean:
      return tinygltf::Value(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return tinygltf::Value(j.get<int>());
    case nlohmann::json::value_t::number_float:
      return tinygltf::Value(j.get<double>());
    default:
      return tinygltf::Value();
  }
}

nlohmann::json fromValue(const tinygltf::Value& v) {
  if (v.IsObject()) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& k : v.Keys()) o[k] = fromValue(v.Get(k));
    return o;
  }
  if (v.IsArray()) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t i = 0; i < v.ArrayLen(); ++i)
      a.push_back(fromValue(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  return nullptr;
}

// Appends the elements to buffer 0 as a new buffer view; returns the view's index.
template <typename T>
int addBufferView(tinygltf::Model& model, const T* data, std::size_t count, int target) {
  auto& buffer = model.buffers[0].data;
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.size();
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  buffer.insert(buffer.end(), bytes, bytes + count * sizeof(T));
  view.byteLength = buffer.size() - view.byteOffset;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

}  // namespace

Eigen::Vector3d zUpFromGltf(const Eigen::Vector3d& v) {
  return {v.x(), -v.z(), v.y()};
}
Eigen::Vector3d gltfFromZUp(const Eigen::Vector3d& v) {
  return {v.x(), v.z(), -v.y()};
}

void writeGlb(const std::vector<GltfNode>& nodes, const std::filesystem::path& path) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "pipescan";
  model.buffers.emplace_back();
  tinygltf::Scene scene;

  for (const GltfNode& node : nodes) {
    PIPESCAN_CHECK(node.mesh != nullptr);
    const TriangleMesh& mesh = *node.mesh;
    std::vector<float> positions;
    positions.reserve(mesh.vertices.size() * 3);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const auto& v : mesh.vertices) {
      const Eigen::Vector3f g = gltfFromZUp(v.cast<double>()).cast<float>();
      positions.insert(positions.end(), {g.x(), g.y(), g.z()});
      lo = lo.cwiseMin(g.cast<double>());
      hi = hi.cwiseMax(g.cast<double>());
    }
    std::vector<std::uint32_t> indices;
    indices.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles) indices.insert(indices.end(), t.begin(), t.end());

    const int position_view =
        addBufferView(model, positions.data(), positions.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
    addBufferView(model, indices.data(), indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

    tinygltf::Accessor pa;
    pa.bufferView = position_view;
    pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    pa.type = TINYGLTF_TYPE_VEC3;
    pa.count = mesh.vertices.size();
    pa.minValues = {lo.x(), lo.y(), lo.z()};
    pa.maxValues = {hi.x(), hi.y(), hi.z()};
    tinygltf::Accessor ia;
    ia.bufferView = position_view + 1;
    ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    ia.type = TINYGLTF_TYPE_SCALAR;
    ia.count = indices.size();
    const int position_accessor = static_cast<int>(model.accessors.size());
    model.accessors.push_back(pa);
    model.accessors.push_back(ia);

    tinygltf::Material material;
    material.name = node.name;
    material.pbrMetallicRoughness.baseColorFactor = {node.rgba[0], node.rgba[1], node.rgba[2],
                                                     node.rgba[3]};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.6;
    const int material_index = static_cast<int>(model.materials.size());
    model.materials.push_back(material);

    tinygltf::Primitive primitive;
    primitive.attributes["POSITION"] = position_accessor;
    primitive.indices = position_accessor + 1;
    primitive.material = material_index;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh gltf_mesh;
    gltf_mesh.name = node.name;
    gltf_mesh.primitives.push_back(primitive);
    const int mesh_index = static_cast<int>(model.meshes.size());
    model.meshes.push_back(gltf_mesh);

    tinygltf::Node gltf_node;
    gltf_node.name = node.name;
    gltf_node.mesh = mesh_index;
    if (!node.extras.is_null()) gltf_node.extras = toValue(node.extras);
    scene.nodes.push_back(static_cast<int>(model.nodes.size()));
    model.nodes.push_back(gltf_node);
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // Into memory, then one checked write (the file writer's errors would go unseen).
  tinygltf::TinyGLTF writer;
  std::ostringstream bytes;
  if (!writer.WriteGltfSceneToStream(&model, bytes, false, true))
    throw std::runtime_error(core::str(path.string(), ": cannot encode glTF"));
  core::writeFileAtomic(path, bytes.str());
}

nlohmann::json readGltfNodeExtras(const std::filesystem::path& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  // Debian's tinygltf is built without file-system callbacks: hand it the bytes.
  const std::string bytes = core::readFile(path);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned>(bytes.size());
  const std::string base_dir = path.parent_path().string();
  const bool binary = path.extension() == ".glb";
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, base_dir)
             : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size, base_dir);
  if (!ok) {
    const auto end = err.find('\n');
    throw core::InputError(core::str("not a readable glTF file (", err.substr(0, end), ")"),
                           path.string());
  }
  if (model.nodes.empty()) return nullptr;
  return fromValue(model.nodes.front().extras);
}

}  // namespace pipescan::models
