#include "core/experiment/result_folder.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "core/framework/errors.h"

namespace counterpoise {

namespace {

void SyncFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

std::string HostName() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof(buffer) - 1) != 0 || buffer[0] == '\0') return "unknown-host";
  // A host name has no '/', but a name that did would put the temporary in another folder.
  for (char* c = buffer; *c != '\0'; ++c) {
    if (*c == '/') *c = '_';
  }
  return buffer;
}

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) {
  // The counter tells apart two writes of one file by two threads of one process.
  static std::atomic<unsigned long> counter{0};
  static const std::string host = HostName();
  return path.parent_path() / ("." + path.filename().string() + "." + host + "." + std::to_string(::getpid()) +
                               "." + std::to_string(counter.fetch_add(1)) + ".tmp");
}

void WriteFileAtomically(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = TemporaryPathFor(path);
  // O_CLOEXEC: a sweep forks its runs, which must not inherit a half-written file.
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError(tmp.string() + ": cannot be written: " + std::strerror(errno));
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw RunError(tmp.string() + ": write failed: " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    throw RunError(path.string() + ": cannot be renamed into place: " + ec.message());
  }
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
  std::lock_guard<std::mutex> lock(mutex_);
  // Remembered: the caller opens the path, streams into it and commits it by name.
  auto it = streamed_.find(name);
  if (it == streamed_.end()) it = streamed_.emplace(name, TemporaryPathFor(dir_ / name)).first;
  return it->second;
}

void ResultFolder::Commit(const std::string& name) const {
  std::filesystem::path tmp;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = streamed_.find(name);
    CP_CHECK(it != streamed_.end(), "Commit(\"" + name + "\") without TemporaryPath(\"" + name + "\")");
    tmp = it->second;
    streamed_.erase(it);
  }
  SyncFile(tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, dir_ / name, ec);
  if (ec) throw RunError((dir_ / name).string() + ": cannot be renamed into place: " + ec.message());
}

std::vector<std::string> ResultFolder::CommitPartial() const {
  std::map<std::string, std::filesystem::path> streamed;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    streamed.swap(streamed_);
  }
  std::vector<std::string> kept;
  for (const auto& [name, tmp] : streamed) {
    std::error_code ec;
    if (!std::filesystem::exists(tmp, ec)) continue;
    SyncFile(tmp);
    std::filesystem::rename(tmp, dir_ / PartialName(name), ec);
    if (!ec) kept.push_back(PartialName(name));
  }
  return kept;
}

std::string PartialName(const std::string& name) {
  const std::filesystem::path path(name);
  return (path.parent_path() / (path.stem().string() + ".partial" + path.extension().string())).string();
}

}  // namespace counterpoise
