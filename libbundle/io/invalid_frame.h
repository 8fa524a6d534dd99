// The line a command or report gives for a frame it skips.
#ifndef LIBBUNDLE_IO_INVALID_FRAME_H_
#define LIBBUNDLE_IO_INVALID_FRAME_H_

#include <string>

namespace bundle {

// "frame N invalid: WHY"; WHY is `message` without the "frame N: " the
// sequence readers begin it with.
std::string InvalidFrameLine(int index, const std::string& message);

}  // namespace bundle

#endif  // LIBBUNDLE_IO_INVALID_FRAME_H_
