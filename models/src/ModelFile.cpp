#include "pipescan/models/ModelFile.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <yaml-cpp/yaml.h>

#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "Rounding.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/models/Gltf.hpp"

namespace pipescan::models {
namespace {

using core::InputError;
using core::str;

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {roundMicro(v.x()), roundMicro(v.y()), roundMicro(v.z())};
}

bool isGltf(const std::filesystem::path& p) {
  const auto e = p.extension().string();
  return e == ".glb" || e == ".gltf";
}

// What a sidecar or glTF extras tells about a mesh, before the mesh is read.
struct Metadata {
  int class_id = 0;
  std::string name, slug;
  double unit_scale = 1.0;  // metres per file unit
  char up_axis = 'z';
  std::vector<Port> ports;  // file frame, file units
  bool has_class = false;
};

Eigen::Vector3d yamlVec3(const YAML::Node& n, const std::string& file, const char* what) {
  if (!n || !n.IsSequence() || n.size() != 3)
    throw InputError(str(what, " must be a list of three numbers"), file,
                     n ? n.Mark().line + 1 : 0);
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    try {
      v[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(str(what, " must be a list of three numbers"), file, n.Mark().line + 1);
    }
  }
  if (!v.allFinite()) throw InputError(str(what, " is not finite"), file, n.Mark().line + 1);
  return v;
}

template <typename T>
T yamlScalar(const YAML::Node& n, const std::string& file, const char* what) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(str(what, " has a wrong type"), file, n.Mark().line + 1);
  }
}

Metadata parseSidecar(const std::filesystem::path& path);

// yaml-cpp's own exceptions (a bad conversion deep in a port) end as file:line: reason too.
Metadata readSidecar(const std::filesystem::path& path) {
  try {
    return parseSidecar(path);
  } catch (const YAML::Exception& e) {
    throw InputError(str("YAML: ", e.msg), path.string(), e.mark.is_null() ? 0 : e.mark.line + 1);
  }
}

Metadata parseSidecar(const std::filesystem::path& path) {
  const std::string file = path.string();
  core::checkInputFile(path);  // a regular file within the size limit, named in the error
  const std::string text = core::readFile(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(str("YAML syntax: ", e.msg), file, e.mark.line + 1);
  }
  if (!root.IsMap()) throw InputError("sidecar must be a YAML mapping", file);
  Metadata m;
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (key != "class_id" && key != "name" && key != "slug" && key != "unit_scale" &&
        key != "up_axis" && key != "ports")
      throw InputError(str("unknown key '", key, "'"), file, kv.first.Mark().line + 1);
  }
  if (!root["class_id"]) throw InputError("missing class_id", file);
  m.class_id = yamlScalar<int>(root["class_id"], file, "class_id");
  m.has_class = true;
  if (!findBuiltin(m.class_id))
    throw InputError(str("unknown class id ", m.class_id, " (known: 1 to 6, Table 1)"), file,
                     root["class_id"].Mark().line + 1);
  m.name = root["name"] ? yamlScalar<std::string>(root["name"], file, "name")
                        : findBuiltin(m.class_id)->name;
  if (root["slug"]) m.slug = yamlScalar<std::string>(root["slug"], file, "slug");
  if (root["unit_scale"]) {
    m.unit_scale = yamlScalar<double>(root["unit_scale"], file, "unit_scale");
    if (!(m.unit_scale > 0.0) || !std::isfinite(m.unit_scale))
      throw InputError("unit_scale must be a positive number (metres per file unit)", file,
                       root["unit_scale"].Mark().line + 1);
  }
  m.up_axis = 'z';
  if (root["up_axis"]) {
    const auto up = yamlScalar<std::string>(root["up_axis"], file, "up_axis");
    if (up != "y" && up != "z")
      throw InputError("up_axis must be y or z", file, root["up_axis"].Mark().line + 1);
    m.up_axis = up[0];
  }
  if (root["ports"]) {
    if (!root["ports"].IsSequence())
      throw InputError("ports must be a list", file, root["ports"].Mark().line + 1);
    for (const auto& p : root["ports"]) {
      Port port;
      port.name = p["name"] ? yamlScalar<std::string>(p["name"], file, "port name")
                            : str("p", m.ports.size());
      port.position_m = yamlVec3(p["position"], file, "port position");
      port.axis = yamlVec3(p["axis"], file, "port axis");
      if (port.axis.norm() < 1e-9)
        throw InputError("port axis is zero", file, p["axis"].Mark().line + 1);
      port.axis.normalize();
      if (!p["pipe_diameter"])
        throw InputError("port without pipe_diameter", file, p.Mark().line + 1);
      port.pipe_diameter_m = yamlScalar<double>(p["pipe_diameter"], file, "pipe_diameter");
      if (!(port.pipe_diameter_m > 0.0))
        throw InputError("pipe_diameter must be positive", file,
                         p["pipe_diameter"].Mark().line + 1);
      m.ports.push_back(port);
    }
  }
  return m;
}

// Metadata from the extras that writeModelGlb puts into a .glb (glTF axes, metres).
Metadata metadataFromExtras(const nlohmann::json& extras, const std::string& file) {
  Metadata m;
  m.up_axis = 'y';
  if (!extras.is_object() || !extras.contains("pipescan")) return m;
  try {
    const auto& p = extras.at("pipescan");
    m.class_id = p.at("class_id").get<int>();
    m.has_class = true;
    m.name = p.at("name").get<std::string>();
    m.slug = p.value("slug", std::string());
    for (const auto& q : p.at("ports")) {
      Port port;
      port.name = q.at("name").get<std::string>();
      const auto pos = q.at("position_m").get<std::vector<double>>();
      const auto axis = q.at("axis").get<std::vector<double>>();
      if (pos.size() != 3 || axis.size() != 3) throw std::runtime_error("port vectors");
      port.position_m = {pos[0], pos[1], pos[2]};
      port.axis = Eigen::Vector3d(axis[0], axis[1], axis[2]).normalized();
      port.pipe_diameter_m = q.at("pipe_diameter_m").get<double>();
      m.ports.push_back(port);
    }
  } catch (const std::exception& e) {
    throw InputError(str("malformed pipescan extras (", e.what(), ")"), file);
  }
  if (!findBuiltin(m.class_id)) throw InputError(str("unknown class id ", m.class_id), file);
  return m;
}

// Largest mesh file we hand to assimp (the built-in models are under 2 MB).
constexpr std::uintmax_t kMaxMeshBytes = std::uintmax_t(256) << 20;

// Checked before assimp reads a mesh (here) and after (ValidateDataStructure, then the index
// check in readMesh and the finiteness check in loadModel). assimp's FindInvalidData is left
// out: it drops a mesh with a NaN vertex, and "no meshes remaining" says less than ours.
//
// assimp's PLY reader loops forever on a header that never ends and trusts the element counts
// it declares: check the header's shape and that the file can hold what it declares.
void checkPlyHeader(const std::filesystem::path& path, std::uintmax_t file_bytes) {
  const std::string file = path.string();
  std::string head(std::size_t(1) << 16, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
  }
  // The line itself, as assimp wants it: "end_header)" once kept its reader looking for ever.
  std::size_t end = std::string::npos;
  for (std::size_t at = head.find("\nend_header"); at != std::string::npos;
       at = head.find("\nend_header", at + 1)) {
    const std::size_t after = at + 11;
    if (after < head.size() && (head[after] == '\n' || head[after] == '\r')) {
      end = at + 1;
      break;
    }
  }
  if (end == std::string::npos)
    throw InputError("PLY header has no end_header line in its first 64 kB", file);
  std::istringstream lines(head.substr(0, end));
  std::string line, format;
  std::uintmax_t elements = 0;
  int number = 0;
  // Every line one of PLY's own, element lines exactly "element <name> <count>": assimp
  // matches keywords loosely and then trusts what it read ("element 888...face 4" once made it
  // allocate without bound).
  auto identifier = [](const std::string& w) {
    if (w.empty() || !(std::isalpha(static_cast<unsigned char>(w[0])) || w[0] == '_')) return false;
    for (char ch : w)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
    return true;
  };
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word, name, count_word, extra;
    words >> word;
    if (number == 1 && line != "ply")
      throw InputError("a PLY file starts with a line 'ply'", file, 1);
    if (word == "property") {
      // "property <type> <name>" or "property list <count type> <type> <name>", PLY's types
      // only: a property named "x\xb2" once made assimp ask for 30 GB.
      static const char* kTypes[] = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                     "float", "double", "int8",    "uint8",  "int16", "uint16",
                                     "int32", "uint32", "float32", "float64"};
      auto type = [](const std::string& t) {
        for (const char* k : kTypes)
          if (t == k) return true;
        return false;
      };
      std::vector<std::string> rest;
      for (std::string w; words >> w;) rest.push_back(w);
      const bool ok = (rest.size() == 2 && type(rest[0]) && identifier(rest[1])) ||
                      (rest.size() == 4 && rest[0] == "list" && type(rest[1]) && type(rest[2]) &&
                       identifier(rest[3]));
      if (!ok)
        throw InputError(
            str("PLY property line must be 'property <type> <name>': '", line.substr(0, 40), "'"),
            file, number);
      continue;
    }
    if (word == "ply" || word == "comment" || word == "obj_info" ||
        (word.empty() && line.find_first_not_of(" \t") == std::string::npos))
      continue;
    if (word == "format") {
      words >> format;
      continue;
    }
    if (word != "element")
      throw InputError(str("PLY header line is not a PLY keyword line: '", line.substr(0, 40), "'"),
                       file, number);
    words >> name >> count_word >> extra;
    char* stop = nullptr;
    const double count = std::strtod(count_word.c_str(), &stop);
    if (!identifier(name) || count_word.empty() || *stop != '\0' || !extra.empty() ||
        !(count >= 0 && count <= 1e9) || count != std::floor(count))
      throw InputError(
          str("PLY element line must be 'element <name> <count>': '", line.substr(0, 40), "'"),
          file, number);
    elements += static_cast<std::uintmax_t>(count);
  }
  // Every element takes at least 2 characters in ASCII ("0\n") and 1 byte in binary.
  const std::uintmax_t least = format == "ascii" ? 2 * elements : elements;
  if (least > file_bytes)
    throw InputError(str("PLY header declares ", elements, " elements, more than the file's ",
                         file_bytes, " bytes can hold"),
                     file);
}

// Every face has vertices, and only vertices its mesh has.
void checkFaces(const aiScene& scene, const std::filesystem::path& path) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* am = scene.mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices == 0 || !face.mIndices)
        throw InputError(str("mesh ", m, " face ", f, " has no vertices"), path.string());
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= am->mNumVertices)
          throw InputError(str("mesh ", m, " face ", f, " uses vertex ", face.mIndices[k], " of ",
                               am->mNumVertices),
                           path.string());
    }
  }
}

TriangleMesh readMesh(const std::filesystem::path& path) {
  const std::uintmax_t file_bytes = core::checkInputFile(path, kMaxMeshBytes);
  {
    std::ifstream in(path, std::ios::binary);
    char magic[3] = {};
    in.read(magic, 3);
    // Whatever assimp would read as PLY: by its extension, or by its first word ("ply*" too).
    std::string ext = path.extension().string();
    for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext == ".ply" || std::string(magic, 3) == "ply") checkPlyHeader(path, file_bytes);
  }
  Assimp::Importer importer;
  // Only positions matter; dropping normals first lets welding merge what STL repeats.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS);
  // Read and validated first (assimp's ValidateDataStructure, then our own check), and only
  // then post-processed: Triangulate asserts (abort) on a face without indices, which a PLY
  // with fewer face lines than it declares gives and the validation lets through.
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode)
    throw InputError(str("assimp cannot read it (", importer.GetErrorString(), ")"), path.string());
  checkFaces(*scene, path);
  // Welding makes edge topology checkable on formats that repeat vertices (STL); pre-transform
  // flattens the node hierarchy into the file's own frame.
  scene = importer.ApplyPostProcessing(aiProcess_RemoveComponent | aiProcess_Triangulate |
                                       aiProcess_JoinIdenticalVertices |
                                       aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw InputError(str("assimp cannot read it (", importer.GetErrorString(), ")"), path.string());
  checkFaces(*scene, path);  // and again after assimp's steps, before we index with them
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      mesh.vertices.emplace_back(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back(
          {offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]});
    }
  }
  return mesh;
}

}  // namespace

nlohmann::json modelMetadata(const Model& model, bool gltf_axes) {
  nlohmann::json ports = nlohmann::json::array();
  for (const Port& p : model.ports) {
    const Eigen::Vector3d pos = gltf_axes ? gltfFromZUp(p.position_m) : p.position_m;
    const Eigen::Vector3d axis = gltf_axes ? gltfFromZUp(p.axis) : p.axis;
    ports.push_back({{"name", p.name},
                     {"position_m", vec(pos)},
                     {"axis", vec(axis)},
                     {"pipe_diameter_m", roundMicro(p.pipe_diameter_m)}});
  }
  return {
      {"class_id", model.class_id}, {"name", model.name}, {"slug", model.slug}, {"ports", ports}};
}

void writeModelGlb(const Model& model, const std::filesystem::path& path) {
  nlohmann::json extras = {{"pipescan", modelMetadata(model, true)}};
  // PVC grey, as the real objects are.
  writeGlb({{model.slug, &model.mesh, {0.55, 0.57, 0.60, 1.0}, extras}}, path);
}

void validatePorts(const Model& model, const std::string& source, const LoadConfig& config) {
  for (const Port& p : model.ports) {
    if (!p.position_m.allFinite() || !p.axis.allFinite())
      throw InputError(str("port '", p.name, "' is not finite"), source);
    const ClosestPoint c = closestPoint(model.mesh, p.position_m);
    if (c.distance > config.port_tolerance_m)
      throw InputError(str("port '", p.name, "' is ", c.distance * 1e3,
                           " mm from the mesh surface (not on the mesh)"),
                       source);
    const double outside = windingNumber(model.mesh, p.position_m + config.port_probe_m * p.axis);
    const double inside = windingNumber(model.mesh, p.position_m - config.port_probe_m * p.axis);
    if (!(outside < 0.5 && inside > 0.5))
      throw InputError(str("port '", p.name, "' axis does not point out of the mesh"), source);
  }
}

Model loadModel(const std::filesystem::path& mesh_file,
                const std::optional<std::filesystem::path>& sidecar, const LoadConfig& config) {
  const std::string file = mesh_file.string();
  core::checkInputFile(mesh_file);  // a regular file within the size limit, named in the error
  Metadata meta;
  if (sidecar)
    meta = readSidecar(*sidecar);
  else if (isGltf(mesh_file))
    meta = metadataFromExtras(readGltfNodeExtras(mesh_file), file);
  if (!meta.has_class)
    throw InputError("no class id: give a sidecar (--sidecar FILE, see models/README.md)", file);
  // glTF is Y up whatever the sidecar says; other formats default to Z up.
  if (isGltf(mesh_file)) meta.up_axis = 'y';

  TriangleMesh mesh = readMesh(mesh_file);
  if (mesh.triangles.empty()) throw InputError("mesh has no triangles", file);
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) throw InputError("mesh has a NaN or infinite vertex", file);
  if (!(analyze(mesh).area_m2 > 0.0))
    throw InputError("mesh has no area (all triangles degenerate)", file);

  Model model;
  model.class_id = meta.class_id;
  model.name = meta.name;
  model.slug = meta.slug.empty() ? mesh_file.stem().string() : meta.slug;
  const bool y_up = meta.up_axis == 'y';
  for (auto& v : mesh.vertices) {
    Eigen::Vector3d p = v.cast<double>() * meta.unit_scale;
    if (y_up) p = zUpFromGltf(p);
    v = p.cast<float>();
  }
  model.mesh = std::move(mesh);
  for (Port p : meta.ports) {
    // Sidecar lengths are in file units; glTF extras are already in metres.
    const double s = sidecar ? meta.unit_scale : 1.0;
    p.position_m *= s;
    p.pipe_diameter_m *= s;
    if (y_up) {
      p.position_m = zUpFromGltf(p.position_m);
      p.axis = zUpFromGltf(p.axis);
    }
    model.ports.push_back(p);
  }
  validatePorts(model, file, config);
  return model;
}

}  // namespace pipescan::models
