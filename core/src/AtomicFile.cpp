#include "pipescan/core/AtomicFile.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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
  // rename() would replace a device node or a folder's entry of another kind (run as root,
  // `--out /dev/null` once replaced the device with a file): only files are replaced.
  std::error_code ec;
  const auto type = std::filesystem::symlink_status(path_, ec).type();
  if (type != std::filesystem::file_type::not_found && type != std::filesystem::file_type::regular)
    throw InputError("exists and is not a regular file; pipescan only replaces files",
                     path_.string());
  std::filesystem::rename(temp_, path_);
  committed_ = true;
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  writeFileAtomic(path, {bytes});
}

void writeFileAtomic(const std::filesystem::path& path,
                     std::initializer_list<std::string_view> pieces) {
  AtomicFile file(path);
  // POSIX calls, every result checked: a full disk (ENOSPC) or a quota surfaces here as an
  // error naming the file and the reason, and the temporary goes with the AtomicFile.
  auto fail = [&](const char* what) {
    throw std::runtime_error(
        str(path.string(), ": cannot ", what, " (", std::strerror(errno), ")"));
  };
  const int fd = ::open(file.tempPath().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("create the file");
  for (std::string_view piece : pieces) {
    const char* at = piece.data();
    std::size_t left = piece.size();
    while (left > 0) {
      const ssize_t n = ::write(fd, at, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int saved = errno == 0 ? ENOSPC : errno;
        ::close(fd);
        errno = saved;
        fail("write");
      }
      at += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  if (::close(fd) != 0) fail("write");
  file.commit();
}

std::uintmax_t checkInputFile(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found)
    throw InputError("file not found", path.string());
  if (ec) throw InputError(str("cannot open file (", ec.message(), ")"), path.string());
  if (status.type() == std::filesystem::file_type::directory)
    throw InputError("is a folder, not a file", path.string());
  if (status.type() != std::filesystem::file_type::regular)
    throw InputError("is not a regular file (a device, a pipe or a socket)", path.string());
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(str("cannot open file (", ec.message(), ")"), path.string());
  if (size > max_bytes)
    throw InputError(
        str("is ", size, " bytes, more than the ", max_bytes, "-byte limit for this kind of input"),
        path.string());
  return size;
}

std::string readFile(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  checkInputFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open file", path.string());
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError("cannot read file", path.string());
  return buffer.str();
}

}  // namespace pipescan::core
