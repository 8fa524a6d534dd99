// One name table per enum, from which its Name and FromString come (and the
// config reader's allowed values, libbundle/io/config_fields.h):
//
//   enum class FeatureType { kSift, kOrb };
//   inline constexpr EnumName<FeatureType> kFeatureTypeNames[] = {
//       {FeatureType::kSift, "sift"}, {FeatureType::kOrb, "orb"}};
//   const char* FeatureTypeName(FeatureType t) {
//     return EnumToName(kFeatureTypeNames, t);
//   }
//   bool ParseFeatureType(const std::string& s, FeatureType* t) {
//     return EnumFromName(kFeatureTypeNames, s, t);
//   }
//
// A table lists every value once, in the order messages list them.
#ifndef LIBBUNDLE_UTIL_ENUM_NAMES_H_
#define LIBBUNDLE_UTIL_ENUM_NAMES_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace bundle {

template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

// The name of `value`; "unknown" for a value the table lacks.
template <typename Enum, size_t N>
const char* EnumToName(const EnumName<Enum> (&table)[N], Enum value) {
  for (const EnumName<Enum>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return "unknown";
}

// Sets *value to the entry named `name`; false (and *value unchanged) when
// no entry has that name.
template <typename Enum, size_t N>
bool EnumFromName(const EnumName<Enum> (&table)[N], std::string_view name,
                  Enum* value) {
  for (const EnumName<Enum>& entry : table) {
    if (name == entry.name) {
      *value = entry.value;
      return true;
    }
  }
  return false;
}

// "a, b, c": the names in table order, for messages.
template <typename Enum, size_t N>
std::string EnumNameList(const EnumName<Enum> (&table)[N],
                         const char* separator = ", ") {
  std::string list;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) list += separator;
    list += table[i].name;
  }
  return list;
}

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_ENUM_NAMES_H_
