#include "libbundle/util/byte_io.h"

#include <array>

namespace bundle {
namespace {

std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t n = 0; n < 256; ++n) {
    uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

}  // namespace

uint32_t Crc32(const char* data, size_t size) {
  static const std::array<uint32_t, 256> table = MakeCrcTable();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t k = 0; k < size; ++k) {
    c = table[(c ^ static_cast<unsigned char>(data[k])) & 0xff] ^ (c >> 8);
  }
  return c ^ 0xFFFFFFFFu;
}

}  // namespace bundle
