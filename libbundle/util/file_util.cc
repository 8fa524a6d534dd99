#include "libbundle/util/file_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bundle {
namespace {

std::string TempPathFor(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

Status SyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0)
    return IoError("cannot reopen " + path + ": " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return IoError("fsync " + path + ": " + std::strerror(errno));
  return Status::Ok();
}

}  // namespace

Status CheckReadableFile(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) {
    return NotFound("'" + path + "' does not exist");
  }
  if (std::filesystem::is_directory(status)) {
    return IoError("'" + path + "' is a directory");
  }
  if (::access(path.c_str(), R_OK) != 0) {
    return IoError(path + ": cannot open for reading: " + std::strerror(errno));
  }
  return Status::Ok();
}

StatusOr<std::string> ReadFileToString(const std::string& path) {
  BUNDLE_RETURN_IF_ERROR(CheckReadableFile(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return IoError(path + ": cannot open for reading: " + std::strerror(errno));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return IoError(path + ": read failed");
  return buffer.str();
}

Status WriteFileAtomically(const std::string& path,
                           const std::string& contents) {
  return WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    return Status::Ok();
  });
}

Status WriteFileAtomically(const std::string& path,
                           const std::function<Status(std::ostream&)>& write) {
  const std::string tmp = TempPathFor(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      // Named by the file the caller asked for, not by its temp name.
      const std::string why = std::strerror(errno);
      const std::filesystem::path folder =
          std::filesystem::path(path).parent_path();
      std::error_code ec;
      if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
        return IoError("cannot write " + path + ": folder '" + folder.string() +
                       "' does not exist");
      }
      return IoError("cannot write " + path + ": " + why);
    }
    errno = 0;
    Status status = write(out);
    out.flush();
    if (status.ok() && !out) {
      status = IoError("cannot write " + path + ": " +
                       (errno != 0 ? std::strerror(errno) : "write failed"));
    }
    if (!status.ok()) {
      out.close();
      std::remove(tmp.c_str());
      return status;
    }
  }
  Status synced = SyncFile(tmp);
  if (!synced.ok()) {
    std::remove(tmp.c_str());
    return synced;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return IoError("cannot rename " + tmp + " to " + path + ": " + why);
  }
  return Status::Ok();
}

Status CreateDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return IoError("cannot create folder " + path + ": " + ec.message());
  return Status::Ok();
}

std::string JoinPath(const std::string& dir, const std::string& name) {
  if (dir.empty()) return name;
  if (dir.back() == '/') return dir + name;
  return dir + "/" + name;
}

}  // namespace bundle
