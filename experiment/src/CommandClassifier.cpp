// The command protocol of an outside classifier: a path per line out, a JSON line of scores
// back, under a time limit per crop.
#include "pipescan/experiment/CommandClassifier.hpp"

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"

extern char** environ;

namespace pipescan::experiment {

namespace {

namespace fs = std::filesystem;
using recognition::ClassifierError;

class CommandProcess {
 public:
  CommandProcess(std::string name, std::string command, double timeout_s)
      : name_(std::move(name)), command_(std::move(command)), timeout_s_(timeout_s) {}
  ~CommandProcess() { stop(); }

  std::vector<double> classify(const recognition::Points& crop, const std::string& crop_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pid_ < 0) start();
    const fs::path file = scratch_ / core::str("crop-", count_++, ".pcd");
    core::LabelledCloud cloud(crop.size());
    for (std::size_t i = 0; i < crop.size(); ++i)
      cloud[i].x = crop[i].x(), cloud[i].y = crop[i].y(), cloud[i].z = crop[i].z();
    core::writePcd(cloud, file);
    const std::string line = file.string() + "\n";
    if (::write(to_child_, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
      fail(crop_id, "the command no longer reads its input (it exited?)");
    const std::string answer = readLine(crop_id);
    std::error_code ec;
    fs::remove(file, ec);
    const nlohmann::json j = nlohmann::json::parse(answer, nullptr, false);
    const nlohmann::json& scores = j.is_object() && j.contains("scores") ? j["scores"] : j;
    if (!scores.is_array())
      fail(crop_id, core::str("answered '", core::printable(answer.substr(0, 80)),
                              "', not a JSON list of six scores"));
    std::vector<double> out;
    for (const auto& v : scores) {
      if (!v.is_number()) fail(crop_id, "a score is not a number");
      out.push_back(v.get<double>());
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& crop_id, const std::string& why) {
    stop();
    throw ClassifierError(
        core::str("classifier '", name_, "' (", command_, ") on ", crop_id, ": ", why));
  }

  void start() {
    ::signal(SIGPIPE, SIG_IGN);  // a command that exits is an error to report, not a kill
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/pipescan-classifier-XXXXXX";
    if (!::mkdtemp(pattern.data()))
      throw std::runtime_error(core::str(pattern, ": cannot make the classifier's scratch folder"));
    scratch_ = pattern;
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) throw std::runtime_error("cannot make pipes");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    for (int fd : {in[0], in[1], out[0], out[1]}) posix_spawn_file_actions_addclose(&actions, fd);
    const char* argv[] = {"/bin/sh", "-c", command_.c_str(), nullptr};
    const int rc =
        posix_spawn(&pid_, "/bin/sh", &actions, nullptr, const_cast<char**>(argv), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in[0]);
    ::close(out[1]);
    to_child_ = in[1], from_child_ = out[0];
    if (rc != 0) {
      pid_ = -1;
      throw ClassifierError(
          core::str("classifier '", name_, "': cannot start /bin/sh -c ", command_));
    }
  }

  // One line of the command's output within the time limit.
  std::string readLine(const std::string& crop_id) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_);
    std::string line;
    for (;;) {
      const auto newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return line;
      }
      if (buffer_.size() > (1u << 20)) fail(crop_id, "answered a line of over 1 MB");
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0)
        fail(crop_id, core::str("no answer within ", timeout_s_, " s (--classifier-timeout)"));
      pollfd p{from_child_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(from_child_, chunk, sizeof chunk);
      if (n <= 0) fail(crop_id, "the command exited without answering");
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  void stop() {
    if (pid_ > 0) {
      ::close(to_child_);  // end of input: a well-behaved command exits
      ::close(from_child_);
      int status = 0;
      for (int i = 0; i < 50 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i) ::usleep(20000);
      if (::waitpid(pid_, &status, WNOHANG) == 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
      }
      pid_ = -1;
    }
    std::error_code ec;
    if (!scratch_.empty()) fs::remove_all(scratch_, ec);
    scratch_.clear();
  }

  std::string name_, command_;
  double timeout_s_;
  std::mutex mutex_;
  pid_t pid_ = -1;
  int to_child_ = -1, from_child_ = -1;
  fs::path scratch_;
  std::string buffer_;
  std::size_t count_ = 0;
};

}  // namespace

recognition::CropClassifier commandClassifier(const std::string& name, const std::string& command,
                                              double timeout_s) {
  auto process = std::make_shared<CommandProcess>(name, command, timeout_s);
  return {name,
          [process](const recognition::Points& crop, const std::string& crop_id) {
            return process->classify(crop, crop_id);
          },
          {}};
}

std::pair<std::string, std::string> splitClassifierCommand(const std::string& value) {
  const auto equals = value.find('=');
  if (equals == std::string::npos || equals + 1 == value.size())
    throw core::InputError(
        core::str("--classifier-cmd: '", core::printable(value), "' is not NAME=COMMAND"));
  const std::string name = value.substr(0, equals);
  if (const std::string problem = recognition::classifierNameProblem(name); !problem.empty())
    throw core::InputError("--classifier-cmd: " + problem);
  return {name, value.substr(equals + 1)};
}

std::vector<recognition::CropClassifier> commandClassifiers(const std::vector<std::string>& values,
                                                            double timeout_s) {
  std::vector<recognition::CropClassifier> out;
  for (const std::string& v : values) {
    const auto [name, command] = splitClassifierCommand(v);
    out.push_back(commandClassifier(name, command, timeout_s));
  }
  return out;
}

}  // namespace pipescan::experiment
