#include "libbundle/io/ply.h"

#include <cstdint>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "libbundle/util/file_util.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::ScopedTempDir;
using testing::WriteTextFile;

TriangleMesh RandomMesh(bool normals, bool colors, std::mt19937* rng) {
  TriangleMesh mesh;
  std::uniform_real_distribution<float> coord(-2.f, 2.f);
  std::uniform_int_distribution<int> byte(0, 255);
  const int n = 50;
  for (int i = 0; i < n; ++i) {
    mesh.vertices.emplace_back(coord(*rng), coord(*rng), coord(*rng));
    if (normals) {
      mesh.normals.push_back(
          Vector3f(coord(*rng), coord(*rng), coord(*rng)).normalized());
    }
    if (colors) {
      mesh.colors.emplace_back(byte(*rng), byte(*rng), byte(*rng));
    }
  }
  std::uniform_int_distribution<int> index(0, n - 1);
  for (int f = 0; f < 80; ++f) {
    mesh.faces.emplace_back(index(*rng), index(*rng), index(*rng));
  }
  return mesh;
}

void ExpectSameMesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.normals.size(), b.normals.size());
  ASSERT_EQ(a.colors.size(), b.colors.size());
  ASSERT_EQ(a.faces.size(), b.faces.size());
  for (size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_EQ(a.vertices[i], b.vertices[i]) << i;
    if (a.HasNormals()) EXPECT_EQ(a.normals[i], b.normals[i]) << i;
    if (a.HasColors()) EXPECT_EQ(a.colors[i], b.colors[i]) << i;
  }
  for (size_t f = 0; f < a.faces.size(); ++f) {
    EXPECT_EQ(a.faces[f], b.faces[f]) << f;
  }
}

TEST(Ply, RoundTripsBinaryAndAsciiExactly) {
  std::mt19937 rng(11);
  ScopedTempDir dir;
  for (PlyFormat format : {PlyFormat::kBinaryLittleEndian, PlyFormat::kAscii}) {
    for (int variant = 0; variant < 4; ++variant) {
      const TriangleMesh mesh =
          RandomMesh(variant & 1, (variant & 2) != 0, &rng);
      const std::string path = dir.File("mesh.ply");
      ASSERT_TRUE(WritePly(path, mesh, format).ok());
      StatusOr<TriangleMesh> read = ReadPly(path);
      ASSERT_TRUE(read.ok()) << read.status().ToString();
      ExpectSameMesh(mesh, *read);
    }
  }
}

TEST(Ply, WritesBinaryLittleEndianLayout) {
  TriangleMesh mesh;
  mesh.vertices = {Vector3f(1, 2, 3), Vector3f(4, 5, 6), Vector3f(7, 8, 9)};
  mesh.colors = {Vector3ub(10, 20, 30), Vector3ub(40, 50, 60),
                 Vector3ub(70, 80, 90)};
  mesh.faces = {Vector3i(0, 1, 2)};
  ScopedTempDir dir;
  const std::string path = dir.File("mesh.ply");
  ASSERT_TRUE(WritePly(path, mesh).ok());
  StatusOr<std::string> data = ReadFileToString(path);
  ASSERT_TRUE(data.ok());
  const size_t body = data->find("end_header\n") + 11;
  ASSERT_EQ(data->size(), body + 3 * (12 + 3) + 1 + 12);
  EXPECT_NE(data->find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(data->find("property uchar red\n"), std::string::npos);
  EXPECT_NE(data->find("property list uchar int vertex_indices\n"),
            std::string::npos);
  float y = 0;
  std::memcpy(&y, data->data() + body + 4, 4);
  EXPECT_EQ(y, 2.f);
  EXPECT_EQ(static_cast<uint8_t>((*data)[body + 12 + 15 + 1]), 50);
}

TEST(Ply, ReadsAsciiWithExtraPropertiesQuadsAndFloatColors) {
  ScopedTempDir dir;
  const std::string path = dir.File("mesh.ply");
  WriteTextFile(path,
                "ply\r\n"
                "format ascii 1.0\n"
                "comment made by hand\n"
                "obj_info nothing\n"
                "element vertex 4\n"
                "property double x\n"
                "property float confidence\n"
                "property double y\n"
                "property double z\n"
                "property list uchar float junk\n"
                "property float red\n"
                "property float green\n"
                "property float blue\n"
                "property float alpha\n"
                "element face 1\n"
                "property uchar flags\n"
                "property list int int vertex_index\n"
                "element camera 1\n"
                "property float view_px\n"
                "end_header\n"
                "0 0.5 0 0 2 9 9 1 0 0.5 1\n"
                "1 0.5 0 0 0 0 1 0 1\n"
                "1 0.5 1 0 1 7 0 0 1 1\n"
                "0 0.5 1 0 0 1 1 1 1\n"
                "5 4 0 1 2 3\n"
                "42\n");
  StatusOr<TriangleMesh> read = ReadPly(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->vertices.size(), 4u);
  EXPECT_EQ(read->vertices[2], Vector3f(1, 1, 0));
  EXPECT_FALSE(read->HasNormals());
  ASSERT_TRUE(read->HasColors());
  EXPECT_EQ(read->colors[0], Vector3ub(255, 0, 128));
  ASSERT_EQ(read->faces.size(), 2u);
  EXPECT_EQ(read->faces[0], Vector3i(0, 1, 2));
  EXPECT_EQ(read->faces[1], Vector3i(0, 2, 3));
}

void AppendBigEndian32(const void* value, std::string* out) {
  char bytes[4];
  std::memcpy(bytes, value, 4);
  for (int k = 3; k >= 0; --k) out->push_back(bytes[k]);
}

TEST(Ply, ReadsBinaryBigEndian) {
  std::string data =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 1\nproperty list uchar uint vertex_indices\n"
      "end_header\n";
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const float v = static_cast<float>(i * 3 + k) + 0.25f;
      AppendBigEndian32(&v, &data);
    }
    for (int k = 0; k < 3; ++k) data.push_back(static_cast<char>(100 + i));
  }
  data.push_back(3);
  for (uint32_t index : {2u, 1u, 0u}) AppendBigEndian32(&index, &data);
  ScopedTempDir dir;
  const std::string path = dir.File("be.ply");
  ASSERT_TRUE(WriteFileAtomically(path, data).ok());
  StatusOr<TriangleMesh> read = ReadPly(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->vertices.size(), 3u);
  EXPECT_EQ(read->vertices[1], Vector3f(3.25f, 4.25f, 5.25f));
  EXPECT_EQ(read->colors[2], Vector3ub(102, 102, 102));
  ASSERT_EQ(read->faces.size(), 1u);
  EXPECT_EQ(read->faces[0], Vector3i(2, 1, 0));
}

TEST(Ply, TruncatedFileNamesElementAndIndex) {
  std::mt19937 rng(2);
  const TriangleMesh mesh = RandomMesh(true, true, &rng);
  ScopedTempDir dir;
  const std::string path = dir.File("mesh.ply");
  ASSERT_TRUE(WritePly(path, mesh).ok());
  StatusOr<std::string> data = ReadFileToString(path);
  ASSERT_TRUE(data.ok());
  const size_t body = data->find("end_header\n") + 11;
  // Cut in the middle of vertex 20 (27 bytes per vertex).
  ASSERT_TRUE(
      WriteFileAtomically(path, data->substr(0, body + 20 * 27 + 5)).ok());
  StatusOr<TriangleMesh> read = ReadPly(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kDataError);
  EXPECT_NE(read.status().message().find(
                "truncated in element 'vertex' at index 20 of 50"),
            std::string::npos)
      << read.status().message();
  // Cut inside the faces.
  ASSERT_TRUE(
      WriteFileAtomically(path, data->substr(0, data->size() - 3)).ok());
  read = ReadPly(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(
                "truncated in element 'face' at index 79 of 80"),
            std::string::npos)
      << read.status().message();
}

struct BadPlyCase {
  const char* text;
  const char* expected;
};

TEST(Ply, BadFilesGiveClearMessages) {
  const char* kHeader =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  const std::string header = kHeader;
  const BadPlyCase cases[] = {
      {"plx\n", "mesh.ply:1: not a PLY file"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n",
       "no 'end_header'"},
      {"ply\nformat utf8 1.0\nend_header\n", "mesh.ply:2: unknown format"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty vec3 x\n"
       "end_header\n",
       "mesh.ply:4: unknown property type 'vec3'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
       "end_header\n0\n",
       "element 'vertex' lacks x, y or z"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty "
       "float y\nproperty float z\nend_header\n0 zero 0\n",
       "mesh.ply:8: cannot parse 'zero'"},
      // A count no body of this size can hold is rejected before any
      // allocation: a corrupt header must not exhaust memory.
      {"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
       "property float x\nproperty float y\nproperty float z\nend_header\n"
       "abc",
       "element 'vertex' has 1000000000000 entries but the body holds only "
       "3 more bytes"},
  };
  ScopedTempDir dir;
  const std::string path = dir.File("mesh.ply");
  std::vector<BadPlyCase> all(std::begin(cases), std::end(cases));
  const std::string out_of_range = header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n";
  const std::string too_few = header + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n";
  all.push_back({out_of_range.c_str(), "face 0 refers to vertex 3 of 3"});
  all.push_back({too_few.c_str(), "face 0 has 2 corners"});
  for (const BadPlyCase& c : all) {
    WriteTextFile(path, c.text);
    StatusOr<TriangleMesh> read = ReadPly(path);
    ASSERT_FALSE(read.ok()) << c.text;
    EXPECT_NE(read.status().message().find(c.expected), std::string::npos)
        << read.status().message() << "\nexpected: " << c.expected;
  }
}

TEST(Ply, WriterRejectsInconsistentMesh) {
  TriangleMesh mesh;
  mesh.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)};
  mesh.faces = {Vector3i(0, 1, 3)};
  ScopedTempDir dir;
  EXPECT_FALSE(WritePly(dir.File("a.ply"), mesh).ok());
  mesh.faces = {Vector3i(0, 1, 2)};
  mesh.colors = {Vector3ub(1, 2, 3)};
  const Status status = WritePly(dir.File("a.ply"), mesh);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("1 colors for 3 vertices"),
            std::string::npos);
}

}  // namespace
}  // namespace bundle
