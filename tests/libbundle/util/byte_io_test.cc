#include "libbundle/util/byte_io.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace bundle {
namespace {

TEST(ByteIo, WritesLittleEndianAndDecodesIt) {
  ByteWriter w;
  w.Le<uint32_t>(0x01020304u);
  w.Le<int16_t>(-2);
  const std::string& bytes = w.bytes();
  ASSERT_EQ(bytes.size(), 6u);
  EXPECT_EQ(bytes, std::string("\x04\x03\x02\x01\xfe\xff", 6));
  EXPECT_EQ(DecodeLe<uint32_t>(bytes.data()), 0x01020304u);
  EXPECT_EQ(DecodeLe<int16_t>(bytes.data() + 4), -2);
}

TEST(ByteIo, RoundTripIsBitExact) {
  ByteWriter w;
  w.Le<int8_t>(-128);
  w.Le<uint64_t>(std::numeric_limits<uint64_t>::max());
  w.Le<int64_t>(std::numeric_limits<int64_t>::min());
  const double nan_with_payload = std::nan("0x1234");
  w.F64(nan_with_payload);
  w.F32(-0.0f);
  w.String("name");
  const std::string bytes = w.Take();
  ByteReader r(bytes, "test.bin");
  int8_t i8 = 0;
  uint64_t u64 = 0;
  int64_t i64 = 0;
  double f64 = 0.0;
  float f32 = 1.0f;
  std::string name;
  ASSERT_TRUE(r.Le("i8", &i8).ok());
  ASSERT_TRUE(r.Le("u64", &u64).ok());
  ASSERT_TRUE(r.Le("i64", &i64).ok());
  ASSERT_TRUE(r.F64("f64", &f64).ok());
  ASSERT_TRUE(r.F32("f32", &f32).ok());
  ASSERT_TRUE(r.String("name", &name).ok());
  EXPECT_TRUE(r.AtEnd());
  EXPECT_EQ(i8, -128);
  EXPECT_EQ(u64, std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(i64, std::numeric_limits<int64_t>::min());
  EXPECT_EQ(std::memcmp(&f64, &nan_with_payload, 8), 0);
  EXPECT_TRUE(std::signbit(f32));
  EXPECT_EQ(name, "name");
}

TEST(ByteIo, ShortInputAndHugeCountsNameTheOffset) {
  ByteWriter w;
  w.Le<uint32_t>(7);
  const std::string bytes = w.Take();
  ByteReader r(bytes, "short.bin");
  uint16_t first = 0;
  ASSERT_TRUE(r.Le("first", &first).ok());
  uint32_t second = 0;
  const Status status = r.Le("second", &second);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kDataError);
  EXPECT_NE(status.message().find("short.bin: truncated at byte offset 2 "
                                  "reading second (needs 4 bytes, 2 left)"),
            std::string::npos)
      << status.message();
  EXPECT_FALSE(r.Count("items", 1, 3).ok());
  EXPECT_TRUE(r.Count("items", 1, 2).ok());
  EXPECT_FALSE(r.Count("items", uint64_t{1} << 62, 8).ok());
}

TEST(ByteIo, Crc32IsZlibs) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc32(check.data(), check.size()), 0xCBF43926u);
  EXPECT_EQ(Crc32(nullptr, 0), 0u);
}

}  // namespace
}  // namespace bundle
