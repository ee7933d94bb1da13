#include "core/result_folder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/errors.h"

namespace counterpoise {

namespace {

void SyncFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw RunError(tmp.string() + ": cannot be written: " + std::strerror(errno));
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      throw RunError(tmp.string() + ": write failed: " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RunError(path.string() + ": cannot be renamed into place: " + ec.message());
}

ResultFolder::ResultFolder(std::filesystem::path dir, bool force) : dir_(std::move(dir)) {
  std::error_code ec;
  if (std::filesystem::exists(dir_, ec)) {
    if (!std::filesystem::is_directory(dir_, ec)) {
      throw InputError(dir_.string() + ": expected a result folder, found a file");
    }
    const bool empty = std::filesystem::is_empty(dir_, ec);
    if (ec) throw InputError(dir_.string() + ": cannot be read: " + ec.message());
    if (!empty) {
      if (!force) {
        throw InputError(dir_.string() +
                         ": the output folder exists and is not empty; choose another --out "
                         "or pass --force to replace it");
      }
      std::filesystem::remove_all(dir_, ec);
      if (ec) throw InputError(dir_.string() + ": cannot be cleared: " + ec.message());
    }
  }
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw InputError(dir_.string() + ": cannot be created: " + ec.message());
  if (::access(dir_.c_str(), W_OK) != 0) {
    throw InputError(dir_.string() + ": the output folder is not writable");
  }
}

void ResultFolder::WriteFile(const std::string& name, const std::string& content) const {
  WriteFileAtomically(dir_ / name, content);
}

std::filesystem::path ResultFolder::TemporaryPath(const std::string& name) const {
  return dir_ / (name + ".tmp");
}

void ResultFolder::Commit(const std::string& name) const {
  SyncFile(TemporaryPath(name));
  std::error_code ec;
  std::filesystem::rename(TemporaryPath(name), dir_ / name, ec);
  if (ec) throw RunError((dir_ / name).string() + ": cannot be renamed into place: " + ec.message());
}

}  // namespace counterpoise
