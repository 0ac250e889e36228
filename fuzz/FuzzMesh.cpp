// The mesh and sidecar loader (models::loadModel, through assimp). Input: the mesh bytes, or
// a sidecar YAML, "\n---8<---\n", then the mesh bytes. The mesh's format comes from its first
// bytes as a user's file name would give it (ply, solid -> stl, glTF -> glb, else obj).
#include "FuzzTarget.hpp"
#include "pipescan/models/ModelFile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  auto [first, second] = fuzz::splitInput(input);
  const std::string_view sidecar = second.empty() ? std::string_view("class_id: 2\n") : first;
  const std::string_view mesh = second.empty() ? first : second;
  const char* ext = mesh.rfind("ply", 0) == 0     ? "ply"
                    : mesh.rfind("solid", 0) == 0 ? "stl"
                    : mesh.rfind("glTF", 0) == 0  ? "glb"
                                                  : "obj";
  const auto mesh_file = fuzz::scratchFile(std::string("mesh.") + ext, mesh);
  const auto sidecar_file = fuzz::scratchFile("mesh.yaml", sidecar);
  fuzz::expectInputErrorOrSuccess([&] { models::loadModel(mesh_file, sidecar_file); });
  return 0;
}
