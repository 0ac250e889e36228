#include "pipescan/core/AtomicFile.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "pipescan/core/Error.hpp"

namespace pipescan::core {

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  // The pid keeps two concurrent writers of one path from sharing a temporary.
  temp_ = path_;
  temp_ += str(".tmp-", ::getpid());
  if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
}

void AtomicFile::commit() {
  if (!std::filesystem::exists(temp_))
    throw std::runtime_error(str(path_.string(), ": nothing was written"));
  std::filesystem::rename(temp_, path_);
  committed_ = true;
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file(path);
  {
    std::ofstream out(file.tempPath(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw std::runtime_error(str(path.string(), ": cannot write"));
  }
  file.commit();
}

std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open file", path.string());
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError("cannot read file", path.string());
  return buffer.str();
}

}  // namespace pipescan::core
