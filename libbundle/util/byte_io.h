// Little-endian binary writer and bounds-checked reader for the project's
// file formats (bundle problems, chunk shards, .sens), and the CRC-32 their
// checksums use. A reader error names the source, the byte offset and what
// was being read; counts are checked against the bytes left before anything
// is allocated, so a corrupt size field is an error, never a huge
// allocation.
#ifndef LIBBUNDLE_UTIL_BYTE_IO_H_
#define LIBBUNDLE_UTIL_BYTE_IO_H_

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "libbundle/util/status.h"

namespace bundle {

// The integral T whose little-endian encoding is the sizeof(T) bytes at
// `bytes` (what ByteWriter::Le writes; ByteReader::Le and readers that
// stream, such as .sens, decode with it).
template <typename T>
T DecodeLe(const char* bytes) {
  static_assert(std::is_integral_v<T>);
  using U = std::make_unsigned_t<T>;
  U u = 0;
  for (size_t k = 0; k < sizeof(T); ++k) {
    u = static_cast<U>(
        u | (static_cast<U>(static_cast<unsigned char>(bytes[k])) << (8 * k)));
  }
  return static_cast<T>(u);
}

class ByteWriter {
 public:
  void Bytes(const void* data, size_t size) {
    out_.append(static_cast<const char*>(data), size);
  }
  template <typename T>
  void Le(T value) {
    static_assert(std::is_integral_v<T>);
    using U = std::make_unsigned_t<T>;
    U u = static_cast<U>(value);
    for (size_t k = 0; k < sizeof(T); ++k) {
      out_.push_back(static_cast<char>(u & 0xff));
      u = static_cast<U>(u >> 8);
    }
  }
  void F64(double value) {
    uint64_t bits;
    std::memcpy(&bits, &value, 8);
    Le(bits);
  }
  void F32(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    Le(bits);
  }
  // A uint32 length, then the bytes.
  void String(const std::string& s) {
    Le<uint32_t>(static_cast<uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  const std::string& bytes() const { return out_; }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class ByteReader {
 public:
  // `bytes` must outlive the reader; `source` names it in errors.
  ByteReader(const std::string& bytes, const std::string& source)
      : bytes_(bytes), source_(source) {}

  Status Need(size_t size, const std::string& what) {
    if (bytes_.size() - offset_ < size) {
      return DataError(source_ + ": truncated at byte offset " +
                       std::to_string(offset_) + " reading " + what +
                       " (needs " + std::to_string(size) + " bytes, " +
                       std::to_string(bytes_.size() - offset_) + " left)");
    }
    return Status::Ok();
  }
  template <typename T>
  Status Le(const std::string& what, T* value) {
    BUNDLE_RETURN_IF_ERROR(Need(sizeof(T), what));
    *value = DecodeLe<T>(bytes_.data() + offset_);
    offset_ += sizeof(T);
    return Status::Ok();
  }
  Status F64(const std::string& what, double* value) {
    uint64_t bits = 0;
    BUNDLE_RETURN_IF_ERROR(Le(what, &bits));
    std::memcpy(value, &bits, 8);
    return Status::Ok();
  }
  Status F32(const std::string& what, float* value) {
    uint32_t bits = 0;
    BUNDLE_RETURN_IF_ERROR(Le(what, &bits));
    std::memcpy(value, &bits, 4);
    return Status::Ok();
  }
  Status Bytes(const std::string& what, size_t size, std::string* out) {
    BUNDLE_RETURN_IF_ERROR(Need(size, what));
    *out = bytes_.substr(offset_, size);
    offset_ += size;
    return Status::Ok();
  }
  // What ByteWriter::String wrote.
  Status String(const std::string& what, std::string* out) {
    uint32_t size = 0;
    BUNDLE_RETURN_IF_ERROR(Le(what + " length", &size));
    return Bytes(what, size, out);
  }
  // A count of items of at least `item_size` bytes each that must fit.
  Status Count(const std::string& what, uint64_t count, size_t item_size) {
    if (item_size > 0 && count > (bytes_.size() - offset_) / item_size) {
      return DataError(source_ + ": at byte offset " + std::to_string(offset_) +
                       ": " + what + " count " + std::to_string(count) +
                       " exceeds the file (truncated or corrupt)");
    }
    return Status::Ok();
  }
  Status Error(const std::string& what) const {
    return DataError(source_ + ": at byte offset " + std::to_string(offset_) +
                     ": " + what);
  }
  size_t offset() const { return offset_; }
  bool AtEnd() const { return offset_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  const std::string source_;
  size_t offset_ = 0;
};

// CRC-32 (IEEE 802.3, as zlib's crc32) of bytes [data, data + size).
uint32_t Crc32(const char* data, size_t size);

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_BYTE_IO_H_
