// The scan's options as files and the command line give them: names, and what is allowed.
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/NameTable.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scanner/ScannerModel.hpp"

namespace pipescan::sim {
namespace {

constexpr core::Named<Deskew> kDeskewNames[] = {
    {Deskew::kNone, "none"}, {Deskew::kPose, "navigation"}, {Deskew::kTruth, "truth"}};
constexpr core::Named<ReconstructionModel> kReconstructionNames[] = {
    {ReconstructionModel::kExact, "exact"}, {ReconstructionModel::kPinhole, "pinhole"}};

}  // namespace

const char* deskewName(Deskew deskew) {
  return core::nameOf(kDeskewNames, deskew);
}

Deskew parseDeskew(const std::string& name) {
  if (const auto d = core::valueNamed(kDeskewNames, name)) return *d;
  throw core::InputError(
      core::str("deskew: '", core::printable(name), "' is not ", core::nameList(kDeskewNames)));
}

const char* reconstructionName(ReconstructionModel model) {
  return core::nameOf(kReconstructionNames, model);
}

ReconstructionModel parseReconstruction(const std::string& name) {
  if (const auto r = core::valueNamed(kReconstructionNames, name)) return *r;
  throw core::InputError(core::str("reconstruction: '", core::printable(name), "' is not ",
                                   core::nameList(kReconstructionNames)));
}

void validateNoiseScale(double noise_scale) {
  if (!(noise_scale >= 0 && noise_scale <= 1e6))
    throw core::InputError(core::str("noise_scale must be 0 to 1e6 (got ", noise_scale, ")"));
}

}  // namespace pipescan::sim
