// Files: whole-file reads and atomic writes (temp file in the same folder,
// fsync, rename), so an interrupted run never leaves a half-written output.
#ifndef LIBBUNDLE_UTIL_FILE_UTIL_H_
#define LIBBUNDLE_UTIL_FILE_UTIL_H_

#include <functional>
#include <ostream>
#include <string>

#include "libbundle/util/status.h"

namespace bundle {

// Ok when `path` names something that can be opened and read as a file;
// else NotFound("'X' does not exist") or IoError("'X' is a directory") (reading
// a folder would give an empty "file") or IoError("X: cannot open for
// reading: <why>"). Every reader of named files goes through this or
// ReadFileToString.
Status CheckReadableFile(const std::string& path);

// Reads a whole file (binary). NotFound if missing, IoError if a directory
// or unreadable (CheckReadableFile).
StatusOr<std::string> ReadFileToString(const std::string& path);

// Writes `contents` to `path` atomically.
Status WriteFileAtomically(const std::string& path,
                           const std::string& contents);

// Streams into a temp file beside `path` through `write`, then renames it into
// place. If `write` returns an error or the stream fails, the temp file is
// removed and `path` is left as it was.
Status WriteFileAtomically(const std::string& path,
                           const std::function<Status(std::ostream&)>& write);

// Creates a folder and its parents; ok if it exists already.
Status CreateDirectories(const std::string& path);

// "dir/name" with exactly one separator.
std::string JoinPath(const std::string& dir, const std::string& name);

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_FILE_UTIL_H_
