#include "libbundle/io/ply.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

enum class ScalarType {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

bool ParseScalarType(const std::string& name, ScalarType* type) {
  static const struct {
    const char* name;
    ScalarType type;
  } kTypes[] = {
      {"char", ScalarType::kInt8},      {"int8", ScalarType::kInt8},
      {"uchar", ScalarType::kUint8},    {"uint8", ScalarType::kUint8},
      {"short", ScalarType::kInt16},    {"int16", ScalarType::kInt16},
      {"ushort", ScalarType::kUint16},  {"uint16", ScalarType::kUint16},
      {"int", ScalarType::kInt32},      {"int32", ScalarType::kInt32},
      {"uint", ScalarType::kUint32},    {"uint32", ScalarType::kUint32},
      {"float", ScalarType::kFloat32},  {"float32", ScalarType::kFloat32},
      {"double", ScalarType::kFloat64}, {"float64", ScalarType::kFloat64},
  };
  for (const auto& entry : kTypes) {
    if (name == entry.name) {
      *type = entry.type;
      return true;
    }
  }
  return false;
}

size_t SizeOf(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kUint8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUint16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUint32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsFloat(ScalarType type) {
  return type == ScalarType::kFloat32 || type == ScalarType::kFloat64;
}

struct Property {
  std::string name;
  ScalarType type = ScalarType::kFloat32;  // the item type for lists
  bool is_list = false;
  ScalarType count_type = ScalarType::kUint8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

enum class Encoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  size_t body_offset = 0;      // byte offset of the first body byte
  size_t body_first_line = 0;  // 1-based line number of the body (ascii)
};

Status ParseHeader(const std::string& path, const std::string& data,
                   Header* header) {
  size_t pos = 0;
  size_t line_number = 0;
  bool have_format = false;
  while (true) {
    if (pos >= data.size()) {
      return DataError(path + ": header has no 'end_header' line");
    }
    size_t end = data.find('\n', pos);
    if (end == std::string::npos) end = data.size();
    const std::string line(Trim(std::string_view(data).substr(pos, end - pos)));
    pos = std::min(end + 1, data.size());
    ++line_number;
    const std::string where = path + ":" + std::to_string(line_number);
    if (line_number == 1) {
      if (line != "ply") {
        return DataError(where + ": not a PLY file (first line must be 'ply')");
      }
      continue;
    }
    const std::vector<std::string> fields = SplitWhitespace(line);
    if (fields.empty()) continue;
    const std::string& keyword = fields[0];
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (fields.size() != 3) {
        return DataError(where + ": expected 'format <encoding> 1.0'");
      }
      if (fields[1] == "ascii") {
        header->encoding = Encoding::kAscii;
      } else if (fields[1] == "binary_little_endian") {
        header->encoding = Encoding::kBinaryLittleEndian;
      } else if (fields[1] == "binary_big_endian") {
        header->encoding = Encoding::kBinaryBigEndian;
      } else {
        return DataError(where + ": unknown format '" + fields[1] +
                         "'; expected ascii, binary_little_endian or "
                         "binary_big_endian");
      }
      have_format = true;
    } else if (keyword == "element") {
      long long count = 0;
      if (fields.size() != 3 || !ParseInt(fields[2], &count) || count < 0) {
        return DataError(where + ": expected 'element <name> <count>'");
      }
      Element element;
      element.name = fields[1];
      element.count = static_cast<size_t>(count);
      header->elements.push_back(element);
    } else if (keyword == "property") {
      if (header->elements.empty()) {
        return DataError(where + ": property before any element");
      }
      Property property;
      if (fields.size() == 5 && fields[1] == "list") {
        property.is_list = true;
        if (!ParseScalarType(fields[2], &property.count_type) ||
            !ParseScalarType(fields[3], &property.type) ||
            IsFloat(property.count_type)) {
          return DataError(where + ": bad list types '" + fields[2] + " " +
                           fields[3] + "'");
        }
        property.name = fields[4];
      } else if (fields.size() == 3) {
        if (!ParseScalarType(fields[1], &property.type)) {
          return DataError(where + ": unknown property type '" + fields[1] +
                           "'");
        }
        property.name = fields[2];
      } else {
        return DataError(where +
                         ": expected 'property <type> <name>' or 'property "
                         "list <count type> <item type> <name>'");
      }
      header->elements.back().properties.push_back(property);
    } else {
      return DataError(where + ": unknown header keyword '" + keyword + "'");
    }
  }
  if (!have_format) return DataError(path + ": header has no 'format' line");
  header->body_offset = pos;
  header->body_first_line = line_number + 1;
  return Status::Ok();
}

// Reads the values of the body one at a time, as doubles (exact for every PLY
// integer type).
class BodyReader {
 public:
  virtual ~BodyReader() = default;
  // False at the end of the data, or (ascii) on a token that is not a number;
  // `error` is then set to "" or to a description.
  virtual bool Read(ScalarType type, double* value, std::string* error) = 0;
};

class AsciiReader : public BodyReader {
 public:
  AsciiReader(const std::string& path, const std::string& data, size_t offset,
              size_t first_line)
      : path_(path), data_(data), pos_(offset), line_(first_line) {}

  bool Read(ScalarType type, double* value, std::string* error) override {
    while (pos_ < data_.size() &&
           std::isspace(static_cast<unsigned char>(data_[pos_]))) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= data_.size()) {
      error->clear();
      return false;
    }
    size_t end = pos_;
    while (end < data_.size() &&
           !std::isspace(static_cast<unsigned char>(data_[end]))) {
      ++end;
    }
    const std::string_view token(data_.data() + pos_, end - pos_);
    pos_ = end;
    if (!ParseDouble(token, value) || !std::isfinite(*value)) {
      *error = path_ + ":" + std::to_string(line_) + ": cannot parse '" +
               std::string(token) + "' as a finite number";
      return false;
    }
    if (!IsFloat(type) && *value != std::floor(*value)) {
      *error = path_ + ":" + std::to_string(line_) + ": '" +
               std::string(token) + "' is not an integer";
      return false;
    }
    return true;
  }

 private:
  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  size_t line_;
};

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

template <typename T>
double Load(const char* bytes, bool swap) {
  char buffer[sizeof(T)];
  std::memcpy(buffer, bytes, sizeof(T));
  if (swap) std::reverse(buffer, buffer + sizeof(T));
  T value;
  std::memcpy(&value, buffer, sizeof(T));
  return static_cast<double>(value);
}

class BinaryReader : public BodyReader {
 public:
  BinaryReader(const std::string& data, size_t offset, bool big_endian)
      : data_(data), pos_(offset), swap_(big_endian == HostIsLittleEndian()) {}

  bool Read(ScalarType type, double* value, std::string* error) override {
    const size_t size = SizeOf(type);
    if (pos_ + size > data_.size()) {
      error->clear();
      return false;
    }
    const char* p = data_.data() + pos_;
    pos_ += size;
    switch (type) {
      case ScalarType::kInt8:
        *value = Load<int8_t>(p, swap_);
        break;
      case ScalarType::kUint8:
        *value = Load<uint8_t>(p, swap_);
        break;
      case ScalarType::kInt16:
        *value = Load<int16_t>(p, swap_);
        break;
      case ScalarType::kUint16:
        *value = Load<uint16_t>(p, swap_);
        break;
      case ScalarType::kInt32:
        *value = Load<int32_t>(p, swap_);
        break;
      case ScalarType::kUint32:
        *value = Load<uint32_t>(p, swap_);
        break;
      case ScalarType::kFloat32:
        *value = Load<float>(p, swap_);
        break;
      case ScalarType::kFloat64:
        *value = Load<double>(p, swap_);
        break;
    }
    return true;
  }

 private:
  const std::string& data_;
  size_t pos_;
  bool swap_;
};

// Slot of a vertex property in (x y z nx ny nz r g b); -1 when unused.
int VertexSlot(const std::string& name) {
  static const char* kNames[][3] = {
      {"x", "", ""},
      {"y", "", ""},
      {"z", "", ""},
      {"nx", "normal_x", ""},
      {"ny", "normal_y", ""},
      {"nz", "normal_z", ""},
      {"red", "r", "diffuse_red"},
      {"green", "g", "diffuse_green"},
      {"blue", "b", "diffuse_blue"},
  };
  for (int slot = 0; slot < 9; ++slot) {
    for (const char* alias : kNames[slot]) {
      if (alias[0] != '\0' && name == alias) return slot;
    }
  }
  return -1;
}

uint8_t ToColorByte(double value, ScalarType type) {
  double scaled = value;
  if (IsFloat(type)) {
    scaled = value * 255.0;
  } else if (type == ScalarType::kUint16 || type == ScalarType::kInt16) {
    scaled = value / 257.0;
  }
  return static_cast<uint8_t>(std::clamp(std::round(scaled), 0.0, 255.0));
}

Status Truncated(const std::string& path, const Element& element, size_t index,
                 const Property& property) {
  return DataError(path + ": truncated in element '" + element.name +
                   "' at index " + std::to_string(index) + " of " +
                   std::to_string(element.count) + " (property '" +
                   property.name + "')");
}

Status ReadFailure(const std::string& path, const std::string& error,
                   const Element& element, size_t index,
                   const Property& property) {
  if (error.empty()) return Truncated(path, element, index, property);
  return DataError(error + " in element '" + element.name + "' index " +
                   std::to_string(index) + " property '" + property.name + "'");
}

void AppendHeader(const TriangleMesh& mesh, PlyFormat format,
                  std::string* out) {
  *out += "ply\n";
  *out += format == PlyFormat::kAscii ? "format ascii 1.0\n"
                                      : "format binary_little_endian 1.0\n";
  *out += "comment written by bundlekit\n";
  *out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  *out += "property float x\nproperty float y\nproperty float z\n";
  if (mesh.HasNormals()) {
    *out += "property float nx\nproperty float ny\nproperty float nz\n";
  }
  if (mesh.HasColors()) {
    *out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  *out += "element face " + std::to_string(mesh.faces.size()) + "\n";
  *out += "property list uchar int vertex_indices\n";
  *out += "end_header\n";
}

template <typename T>
void AppendBinary(T value, std::string* out) {
  char buffer[sizeof(T)];
  std::memcpy(buffer, &value, sizeof(T));
  if (!HostIsLittleEndian()) std::reverse(buffer, buffer + sizeof(T));
  out->append(buffer, sizeof(T));
}

void AppendAsciiFloat(float value, std::string* out) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", static_cast<double>(value));
  *out += buffer;
}

}  // namespace

Status WritePly(const std::string& path, const TriangleMesh& mesh,
                PlyFormat format) {
  const size_t n = mesh.vertices.size();
  if (mesh.HasNormals() && mesh.normals.size() != n) {
    return InvalidArgument("mesh for " + path + " has " +
                           std::to_string(mesh.normals.size()) +
                           " normals for " + std::to_string(n) + " vertices");
  }
  if (mesh.HasColors() && mesh.colors.size() != n) {
    return InvalidArgument("mesh for " + path + " has " +
                           std::to_string(mesh.colors.size()) + " colors for " +
                           std::to_string(n) + " vertices");
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int index = mesh.faces[f][k];
      if (index < 0 || static_cast<size_t>(index) >= n) {
        return InvalidArgument("mesh for " + path + ": face " +
                               std::to_string(f) + " refers to vertex " +
                               std::to_string(index) + " of " +
                               std::to_string(n));
      }
    }
  }
  return WriteFileAtomically(path, [&](std::ostream& stream) {
    std::string out;
    AppendHeader(mesh, format, &out);
    const bool ascii = format == PlyFormat::kAscii;
    // Flush in chunks so a large mesh is never held twice in memory.
    constexpr size_t kChunk = 1 << 20;
    auto maybe_flush = [&]() {
      if (out.size() >= kChunk) {
        stream.write(out.data(), static_cast<std::streamsize>(out.size()));
        out.clear();
      }
    };
    for (size_t i = 0; i < n; ++i) {
      if (ascii) {
        for (int k = 0; k < 3; ++k) {
          if (k > 0) out += ' ';
          AppendAsciiFloat(mesh.vertices[i][k], &out);
        }
        if (mesh.HasNormals()) {
          for (int k = 0; k < 3; ++k) {
            out += ' ';
            AppendAsciiFloat(mesh.normals[i][k], &out);
          }
        }
        if (mesh.HasColors()) {
          for (int k = 0; k < 3; ++k) {
            out += ' ' + std::to_string(static_cast<int>(mesh.colors[i][k]));
          }
        }
        out += '\n';
      } else {
        for (int k = 0; k < 3; ++k) AppendBinary(mesh.vertices[i][k], &out);
        if (mesh.HasNormals()) {
          for (int k = 0; k < 3; ++k) AppendBinary(mesh.normals[i][k], &out);
        }
        if (mesh.HasColors()) {
          for (int k = 0; k < 3; ++k) AppendBinary(mesh.colors[i][k], &out);
        }
      }
      maybe_flush();
    }
    for (const Vector3i& face : mesh.faces) {
      if (ascii) {
        out += "3 " + std::to_string(face[0]) + ' ' + std::to_string(face[1]) +
               ' ' + std::to_string(face[2]) + '\n';
      } else {
        AppendBinary(static_cast<uint8_t>(3), &out);
        for (int k = 0; k < 3; ++k) {
          AppendBinary(static_cast<int32_t>(face[k]), &out);
        }
      }
      maybe_flush();
    }
    stream.write(out.data(), static_cast<std::streamsize>(out.size()));
    return Status::Ok();
  });
}

StatusOr<TriangleMesh> ReadPly(const std::string& path) {
  StatusOr<std::string> contents = ReadFileToString(path);
  if (!contents.ok()) return contents.status();
  const std::string& data = *contents;
  Header header;
  BUNDLE_RETURN_IF_ERROR(ParseHeader(path, data, &header));
  // Every entry of an element takes at least one byte of the body: a larger
  // count is a corrupt header, not a reason to allocate (or loop) that much.
  const size_t body_bytes =
      data.size() - std::min(data.size(), header.body_offset);
  size_t claimed = 0;
  for (const Element& element : header.elements) {
    if (element.count > body_bytes - claimed) {
      return DataError(path + ": element '" + element.name + "' has " +
                       std::to_string(element.count) +
                       " entries but the body holds only " +
                       std::to_string(body_bytes - claimed) +
                       " more bytes (truncated or corrupt file)");
    }
    claimed += element.count;
  }

  std::unique_ptr<BodyReader> reader;
  if (header.encoding == Encoding::kAscii) {
    reader = std::make_unique<AsciiReader>(path, data, header.body_offset,
                                           header.body_first_line);
  } else {
    reader = std::make_unique<BinaryReader>(
        data, header.body_offset,
        header.encoding == Encoding::kBinaryBigEndian);
  }

  TriangleMesh mesh;
  bool have_vertices = false;
  std::string error;
  for (const Element& element : header.elements) {
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    if (is_vertex) {
      if (have_vertices) {
        return DataError(path + ": more than one 'vertex' element");
      }
      have_vertices = true;
    }
    if (is_face && !have_vertices) {
      return DataError(path + ": 'face' element before 'vertex'");
    }
    std::vector<int> slots(element.properties.size(), -1);
    bool has_slot[9] = {false};
    int face_list = -1;
    for (size_t p = 0; p < element.properties.size(); ++p) {
      const Property& property = element.properties[p];
      if (is_vertex && !property.is_list) {
        slots[p] = VertexSlot(property.name);
        if (slots[p] >= 0) has_slot[slots[p]] = true;
      }
      if (is_face && property.is_list &&
          (property.name == "vertex_indices" ||
           property.name == "vertex_index")) {
        face_list = static_cast<int>(p);
      }
    }
    if (is_vertex && !(has_slot[0] && has_slot[1] && has_slot[2])) {
      return DataError(path + ": element 'vertex' lacks x, y or z");
    }
    if (is_face && face_list < 0 && element.count > 0) {
      return DataError(path + ": element 'face' has no 'vertex_indices' list");
    }
    const bool has_normals =
        is_vertex && has_slot[3] && has_slot[4] && has_slot[5];
    const bool has_colors =
        is_vertex && has_slot[6] && has_slot[7] && has_slot[8];
    if (is_vertex) {
      mesh.vertices.resize(element.count);
      if (has_normals) mesh.normals.resize(element.count);
      if (has_colors) mesh.colors.resize(element.count);
    }
    if (is_face) mesh.faces.reserve(element.count);

    std::vector<double> corners;
    for (size_t index = 0; index < element.count; ++index) {
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const Property& property = element.properties[p];
        if (property.is_list) {
          double count_value = 0;
          if (!reader->Read(property.count_type, &count_value, &error)) {
            return ReadFailure(path, error, element, index, property);
          }
          if (count_value < 0 || count_value > (1 << 24)) {
            return DataError(path + ": element '" + element.name + "' index " +
                             std::to_string(index) + " property '" +
                             property.name + "': bad list length " +
                             FormatDouble(count_value, 10));
          }
          const size_t count = static_cast<size_t>(count_value);
          corners.resize(count);
          for (size_t k = 0; k < count; ++k) {
            if (!reader->Read(property.type, &corners[k], &error)) {
              return ReadFailure(path, error, element, index, property);
            }
          }
          if (static_cast<int>(p) != face_list) continue;
          if (count < 3) {
            return DataError(path + ": face " + std::to_string(index) +
                             " has " + std::to_string(count) +
                             " corners; expected at least 3");
          }
          for (size_t k = 0; k < count; ++k) {
            if (corners[k] < 0 || corners[k] >= mesh.vertices.size()) {
              return DataError(path + ": face " + std::to_string(index) +
                               " refers to vertex " +
                               FormatDouble(corners[k], 12) + " of " +
                               std::to_string(mesh.vertices.size()));
            }
          }
          for (size_t k = 1; k + 1 < count; ++k) {
            mesh.faces.emplace_back(static_cast<int>(corners[0]),
                                    static_cast<int>(corners[k]),
                                    static_cast<int>(corners[k + 1]));
          }
          continue;
        }
        double value = 0;
        if (!reader->Read(property.type, &value, &error)) {
          return ReadFailure(path, error, element, index, property);
        }
        const int slot = slots[p];
        if (slot < 0) continue;
        if (slot < 3) {
          mesh.vertices[index][slot] = static_cast<float>(value);
        } else if (slot < 6) {
          if (has_normals) {
            mesh.normals[index][slot - 3] = static_cast<float>(value);
          }
        } else if (has_colors) {
          mesh.colors[index][slot - 6] = ToColorByte(value, property.type);
        }
      }
    }
  }
  return mesh;
}

}  // namespace bundle
