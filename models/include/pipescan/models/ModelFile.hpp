#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "pipescan/models/Model.hpp"

namespace pipescan::models {

/// Class id, name, slug and ports of a model as JSON (the glTF `extras` and catalog entry).
/// With `gltf_axes` the ports are given in glTF's Y-up axes, like the vertices of a .glb.
nlohmann::json modelMetadata(const Model& model, bool gltf_axes);

/// Writes a model as .glb: one node, the metadata under extras["pipescan"].
void writeModelGlb(const Model& model, const std::filesystem::path& path);

/// How loadModel reads a file. Lengths of a sidecar and of the mesh are in file units.
struct LoadConfig {
  double port_tolerance_m = 0.001;  ///< a port must lie this close to the mesh surface
  double port_probe_m = 0.002;      ///< inside/outside probe distance along the port axis
};

/// Loads any mesh assimp reads (STL, OBJ, PLY, glTF, ...) with its sidecar YAML (class id,
/// name, unit scale, up axis, ports: see models/README.md). A .glb/.gltf written by pipescan
/// carries this in its extras, so the sidecar is optional there and overrides when given.
/// Throws core::InputError (file, line, reason) when the model is unusable: missing or
/// unreadable file, empty mesh, NaN vertex, unknown class, port off the mesh or pointing in.
Model loadModel(const std::filesystem::path& mesh_file,
                const std::optional<std::filesystem::path>& sidecar = std::nullopt,
                const LoadConfig& config = {});

/// Checks the ports of a model against its mesh; throws core::InputError naming `source`.
void validatePorts(const Model& model, const std::string& source, const LoadConfig& config = {});

}  // namespace pipescan::models
