#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "pipescan/recognition/network/CropNetworkInput.hpp"
#include "pipescan/recognition/scan/CropClassifier.hpp"

namespace pipescan::recognition {

/// What a weights file says it is (its pipescan.json, written by learning/train_crop_network.py).
struct CropNetworkInfo {
  std::string architecture;  ///< "pointnet": the only one this build runs
  int version = 0;           ///< the input's and the file's layout; this build reads 1
  CropInputConfig input;     ///< points read, fewest crop points given a class
  std::string dataset;       ///< the data card's key of the training set
  std::string description;   ///< one line for the report
};

/// A trained per-crop classifier (a TorchScript module from PyTorch 1.13) run on the CPU, one
/// thread a crop: the crops of a scan are already classified side by side, and one thread
/// keeps each answer independent of how many run.
class CropNetwork {
 public:
  /// Reads a weights file; throws core::InputError naming it when it is missing, truncated,
  /// not TorchScript, without pipescan.json, or of another architecture or version.
  static std::shared_ptr<const CropNetwork> load(const std::filesystem::path& file);
  ~CropNetwork();

  const CropNetworkInfo& info() const;
  const std::filesystem::path& file() const;
  /// The weights file's hash: what tells two trainings of one name apart in output keys.
  const std::string& fingerprint() const;

  /// The six class probabilities (ids 1..6) of a crop (scanner frame, m), each rounded to
  /// 1e-4 and at least 1e-4, so that the last bits of the CPU's arithmetic cannot change an
  /// answer; throws core::InputError naming `crop_id` when it has too few points.
  std::vector<double> scores(const Points& crop, const std::string& crop_id) const;

 private:
  struct Impl;
  explicit CropNetwork(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The name the learned classifier goes by in options, keys and reports.
inline constexpr const char* kCropNetworkName = "pointnet";

/// The weights shipped with pipescan (learning/crop-pointnet.pt in the data folder).
std::filesystem::path defaultCropNetworkFile();

/// The network as one more classifier of the pipeline's crops, named `name`.
CropClassifier networkClassifier(std::shared_ptr<const CropNetwork> network,
                                 const std::string& name = kCropNetworkName);

}  // namespace pipescan::recognition
