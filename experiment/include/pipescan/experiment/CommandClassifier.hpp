#pragma once

// A crop classifier that is another program: `closed-loop --classifier-cmd NAME=CMD`.

#include <string>
#include <utility>
#include <vector>

#include "pipescan/recognition/scan/CropClassifier.hpp"

namespace pipescan::experiment {

/// The classifier `name` answered by `command`, run once through /bin/sh with pipes on its
/// standard input and output. For each crop pipescan writes the crop as a PCD file (x y z in
/// the scanner frame, m) in a scratch folder ($TMPDIR or /tmp, removed after) and sends its
/// absolute path as one line; the command answers with one line of JSON, a list of six scores for
/// class ids 1..6 (or an object with that list under "scores"), and waits for the next path. The
/// command's standard error is the user's. Calls are serialised (one process). A command that
/// exits, answers with something else, or takes more than `timeout_s` for a crop is stopped, and
/// the call throws recognition::ClassifierError naming the crop.
recognition::CropClassifier commandClassifier(const std::string& name, const std::string& command,
                                              double timeout_s);

/// `--classifier-cmd NAME=COMMAND` split and checked: throws core::InputError naming the
/// option for a value without '=', an empty command or a bad name.
std::pair<std::string, std::string> splitClassifierCommand(const std::string& value);
/// Each NAME=COMMAND as a commandClassifier.
std::vector<recognition::CropClassifier> commandClassifiers(const std::vector<std::string>& values,
                                                            double timeout_s);

}  // namespace pipescan::experiment
