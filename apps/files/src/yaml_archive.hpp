#pragma once
// Internal: one definition per file format. A struct's fields are listed once, in a
// `Serialize(Archive& a, T& value)` function template, as Drake's yaml_io does
// (common/yaml/yaml_read_archive.h, yaml_write_archive.h, name_value.h):
//
//     template <typename Archive>
//     void Serialize(Archive& a, perception::Sphere& s) {
//       a.Visit("centre", s.centre_W, Required{});
//       a.Visit("radius", s.radius, Required{}, Positive{});
//     }
//
// and three archives walk that list: YamlReadArchive reads a YAML mapping into the struct
// (unknown keys refused with the file, line and field path; a missing key keeps the struct's
// default, so defaults live only in the library structs; the checks beside a field run on the
// value read), YamlWriteArchive emits it, and KeyCollector lists a mapping's keys for the
// unknown-key check. Hand-written on yaml-cpp: no packaged C++ library does this (Drake's yaml_io
// is not packaged apart from Drake; yaml-cpp's convert<T> has no field names, no line numbers in
// messages and no unknown-key check).
//
// Visit(key, value, options...) takes a value of a Codec<T> scalar type (numbers, bool, text,
// paths, 3-vectors, the enums that specialise Codec), a struct with a Serialize, or a
// std::optional / std::vector / std::map<std::string, T> of those. Group(key, fn, options...)
// is a nested mapping of fields of the same struct (`outliers: {mean_k, stddev}`); fn is a
// generic lambda called with the archive of that mapping. Check(ok, key, problem, where) is a
// check across fields, made only when reading. Options are the tags below (Required, Range,
// Form, ReadOnly, WrittenIf) and checks: any callable taking the value and returning the
// problem, empty when there is none (Positive, NonNegative, Satisfies{predicate, problem}).

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sightline/geometry/atomic_file.hpp"
#include "yaml_reader.hpp"

namespace sightline::apps::internal {

// ---- options ------------------------------------------------------------------------------

/// The key must be present (when `yes`); else the field keeps its value.
struct Required {
  bool yes = true;
};
/// The bounds of a whole number (inclusive); messages "N is outside [minimum, maximum]".
struct Range {
  long long minimum = std::numeric_limits<long long>::min();
  long long maximum = std::numeric_limits<long long>::max();
};
/// The message when a list or mapping is not one (and, with non_empty, when it is empty).
struct Form {
  const char* problem;
  bool non_empty = false;
};
/// Read (an older spelling of a field written under another key), never written.
struct ReadOnly {};
/// Written only when `yes` (read always): a field whose default must not appear in files that
/// did not have it.
struct WrittenIf {
  bool yes = true;
};

struct Positive {
  std::string operator()(double v) const { return v > 0.0 ? "" : "must be positive"; }
};
struct NonNegative {
  std::string operator()(double v) const { return v < 0.0 ? "must not be negative" : ""; }
};
template <typename Predicate>
struct Satisfies {
  Predicate ok;
  const char* problem;
  template <typename T>
  std::string operator()(const T& v) const {
    return ok(v) ? "" : problem;
  }
};
template <typename Predicate>
Satisfies(Predicate, const char*) -> Satisfies<Predicate>;

/// Where a Check across fields points when it fails.
enum class Where {
  value,    ///< at the key's value; the check is made only when the key is present
  mapping,  ///< at the mapping; always made
};

template <typename Tag, typename... Options>
inline constexpr bool kHas = (std::is_same_v<Tag, Options> || ...);

template <typename Tag, typename... Options>
Tag find_option([[maybe_unused]] const Options&... options) {
  Tag found{};
  (
      [&] {
        if constexpr (std::is_same_v<Tag, Options>) found = options;
      }(),
      ...);
  return found;
}

// ---- scalars ------------------------------------------------------------------------------

/// How a scalar type is read and written; specialise for more types (before the first use).
template <typename T, typename Enable = void>
struct Codec;

struct WriteContext {
  /// Where relative paths are relative to (the folder of the file written).
  std::filesystem::path folder;
  /// Numbers in the fewest digits that read back the same (0.99, not 0.98999999999999999);
  /// else yaml-cpp's 17 digits (what scenes store, kept byte for byte).
  bool shortest_numbers = false;
};

inline void write_number(YAML::Emitter& e, const WriteContext& c, double v) {
  if (!c.shortest_numbers || !std::isfinite(v)) {
    e << v;
    return;
  }
  char text[32];
  const auto end = std::to_chars(text, text + sizeof(text), v).ptr;
  e << std::string(text, end);
}

template <>
struct Codec<double> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, double& v) {
    v = r.number(n, f);
  }
  static void write(YAML::Emitter& e, const WriteContext& c, double v) { write_number(e, c, v); }
};
template <>
struct Codec<bool> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, bool& v) {
    v = r.boolean(n, f);
  }
  static void write(YAML::Emitter& e, const WriteContext&, bool v) { e << v; }
};
template <typename T>
struct Codec<T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>> {
  static Range full() {
    const auto maximum = static_cast<unsigned long long>(std::numeric_limits<T>::max());
    const auto limit = static_cast<unsigned long long>(std::numeric_limits<long long>::max());
    return {std::is_signed_v<T> ? static_cast<long long>(std::numeric_limits<T>::min()) : 0,
            static_cast<long long>(std::min(maximum, limit))};
  }
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, T& v,
                   const Range& range) {
    v = static_cast<T>(r.integer(n, f, range.minimum, range.maximum));
  }
  static void write(YAML::Emitter& e, const WriteContext&, T v) { e << v; }
};
template <>
struct Codec<std::string> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, std::string& v) {
    v = r.text(n, f);
  }
  static void write(YAML::Emitter& e, const WriteContext&, const std::string& v) { e << v; }
};
template <>
struct Codec<Eigen::Vector3d> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f,
                   Eigen::Vector3d& v) {
    v = r.triple(n, f);
  }
  static void write(YAML::Emitter& e, const WriteContext&, const Eigen::Vector3d& v) {
    e << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
  }
};
/// Relative to the file's folder when read; written relative to the written file's folder
/// when that gives back the same path, else as it is.
template <>
struct Codec<std::filesystem::path> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f,
                   std::filesystem::path& v) {
    v = r.file(n, f);
  }
  static void write(YAML::Emitter& e, const WriteContext& c, const std::filesystem::path& v) {
    const std::filesystem::path relative = v.lexically_relative(c.folder);
    const bool same = !relative.empty() && !relative.is_absolute() && c.folder / relative == v;
    e << (same ? relative : v).string();
  }
};

/// An enum read and written by name, from its table (sightline/geometry/enum_names.hpp).
template <typename E>
struct Codec<E, std::enable_if_t<std::is_enum_v<E>>> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, E& v) {
    const std::string text = r.text(n, f);
    std::string expected;
    const auto& names = enum_names(E{});
    const std::size_t count = std::size(names);
    for (std::size_t i = 0; i < count; ++i) {
      if (text == names[i].second) {
        v = names[i].first;
        return;
      }
      expected += (i == 0 ? "" : i + 1 == count ? " or " : ", ") + std::string(names[i].second);
    }
    r.fail(f, "'" + text + "': expected " + expected, &n);
  }
  static void write(YAML::Emitter& e, const WriteContext&, E v) {
    for (const auto& [value, name] : enum_names(E{})) {
      if (value == v) e << name;
    }
  }
};

// ---- archives -----------------------------------------------------------------------------

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <typename T>
struct IsVector : std::false_type {};
template <typename T, typename A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <typename T>
struct IsMap : std::false_type {};
template <typename T, typename C, typename A>
struct IsMap<std::map<std::string, T, C, A>> : std::true_type {};

/// Lists the keys of a mapping (for the unknown-key check); reads and writes nothing.
class KeyCollector {
 public:
  static constexpr bool kReading = false;
  template <typename T, typename... Options>
  void Visit(const char* key, T&, const Options&...) {
    keys.emplace_back(key);
  }
  template <typename F, typename... Options>
  void Group(const char* key, F&&, const Options&...) {
    keys.emplace_back(key);
  }
  void Check(bool, const char*, const std::string&, Where = Where::value) {}

  std::vector<std::string> keys;
};

template <typename Archive, typename T>
concept Serializable = requires(Archive& a, T& value) {
  Serialize(a, value);
};

class YamlReadArchive {
 public:
  static constexpr bool kReading = true;

  /// `node` must be a mapping whose keys were checked; `field` is its dotted name.
  YamlReadArchive(const YamlReader& reader, YAML::Node node, std::string field)
      : reader_(reader), node_(std::move(node)), field_(std::move(field)) {}

  /// Reads the mapping `node` (named `field`, empty for the root) into `value`.
  template <typename T>
  static void read_mapping(const YamlReader& reader, const YAML::Node& node,
                           const std::string& field, T& value) {
    KeyCollector keys;
    Serialize(keys, value);
    reader.allow_only(node, field, keys.keys);
    YamlReadArchive archive(reader, node, field);
    Serialize(archive, value);
  }

  template <typename T, typename... Options>
  void Visit(const char* key, T& value, const Options&... options) {
    const std::string field = name(key);
    const YAML::Node node = reader_.child(
        node_, key, field, find_option<Required>(options...).yes && kHas<Required, Options...>);
    if (node) read(node, field, value, options...);
  }

  template <typename F, typename... Options>
  void Group(const char* key, F&& fields, const Options&...) {
    const std::string field = name(key);
    const YAML::Node node = reader_.child(node_, key, field, kHas<Required, Options...>);
    if (!node) return;
    KeyCollector keys;
    fields(keys);
    reader_.allow_only(node, field, keys.keys);
    YamlReadArchive group(reader_, node, field);
    fields(group);
  }

  void Check(bool ok, const char* key, const std::string& problem, Where where = Where::value) {
    if (ok) return;
    if (where == Where::mapping) reader_.fail(name(key), problem, &node_);
    const YAML::Node node = std::as_const(node_)[key];  // const: no key is added
    if (node) reader_.fail(name(key), problem, &node);
  }

  [[nodiscard]] const YamlReader& reader() const { return reader_; }

 private:
  std::string name(const char* key) const {
    if (*key == '\0') return field_;
    return field_.empty() ? key : field_ + "." + key;
  }

  template <typename T, typename... Options>
  void read(const YAML::Node& node, const std::string& field, T& value,
            [[maybe_unused]] const Options&... options) const {
    if constexpr (IsOptional<T>::value) {
      typename T::value_type inner{};
      read(node, field, inner, options...);
      value = std::move(inner);
    } else if constexpr (IsVector<T>::value) {
      const Form form = find_option<Form>(options...);
      if (form.problem != nullptr && (!node.IsSequence() || (form.non_empty && node.size() == 0)))
        reader_.fail(field, form.problem, &node);
      T out;
      for (const auto& item : reader_.items(node, field)) {
        typename T::value_type element{};
        read(item.node, item.field, element, options...);
        out.push_back(std::move(element));
      }
      value = std::move(out);
    } else if constexpr (IsMap<T>::value) {
      const Form form = find_option<Form>(options...);
      if (!node.IsMap())
        reader_.fail(field, form.problem ? form.problem : "expected a mapping", &node);
      T out;
      for (const auto& entry : node) {
        const std::string key = reader_.text(entry.first, field);
        typename T::mapped_type element{};
        read(entry.second, field + "." + key, element, options...);
        out[key] = std::move(element);
      }
      value = std::move(out);
    } else if constexpr (Serializable<YamlReadArchive, T>) {
      read_mapping(reader_, node, field, value);
      check(node, field, value, options...);
    } else {
      if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
        const Range range =
            kHas<Range, Options...> ? find_option<Range>(options...) : Codec<T>::full();
        Codec<T>::read(reader_, node, field, value, range);
      } else {
        Codec<T>::read(reader_, node, field, value);
      }
      check(node, field, value, options...);
    }
  }

  template <typename T, typename... Options>
  void check(const YAML::Node& node, const std::string& field, const T& value,
             [[maybe_unused]] const Options&... options) const {
    (
        [&] {
          if constexpr (std::is_invocable_r_v<std::string, Options, const T&>) {
            if (const std::string problem = options(value); !problem.empty())
              reader_.fail(field, problem, &node);
          }
        }(),
        ...);
  }

  const YamlReader& reader_;
  YAML::Node node_;
  std::string field_;
};

class YamlWriteArchive {
 public:
  static constexpr bool kReading = false;

  YamlWriteArchive(YAML::Emitter& emitter, WriteContext context)
      : e_(emitter), context_(std::move(context)) {}

  /// `value` as a mapping (its Serialize), in the emitter's current style.
  template <typename T>
  void write_mapping(const T& value) {
    e_ << YAML::BeginMap;
    Serialize(*this, const_cast<T&>(value));  // Serialize takes T&; writing does not modify
    e_ << YAML::EndMap;
  }

  template <typename T, typename... Options>
  void Visit(const char* key, const T& value, [[maybe_unused]] const Options&... options) {
    if constexpr (kHas<ReadOnly, Options...>) return;
    if (kHas<WrittenIf, Options...> && !find_option<WrittenIf>(options...).yes) return;
    if constexpr (IsOptional<T>::value) {
      if (!value) return;
    }
    e_ << YAML::Key << key << YAML::Value;
    write(value);
  }

  template <typename F, typename... Options>
  void Group(const char* key, F&& fields, [[maybe_unused]] const Options&... options) {
    if (kHas<WrittenIf, Options...> && !find_option<WrittenIf>(options...).yes) return;
    e_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    fields(*this);
    e_ << YAML::EndMap;
  }

  void Check(bool, const char*, const std::string&, Where = Where::value) {}

  [[nodiscard]] YAML::Emitter& emitter() { return e_; }
  [[nodiscard]] const WriteContext& context() const { return context_; }

 private:
  template <typename T>
  void write(const T& value) {
    if constexpr (IsOptional<T>::value) {
      write(*value);
    } else if constexpr (IsVector<T>::value) {
      e_ << YAML::BeginSeq;
      for (const auto& element : value) write(element);
      e_ << YAML::EndSeq;
    } else if constexpr (IsMap<T>::value) {
      e_ << YAML::BeginMap;
      for (const auto& [key, element] : value) {
        e_ << YAML::Key << key << YAML::Value;
        write(element);
      }
      e_ << YAML::EndMap;
    } else if constexpr (Serializable<YamlWriteArchive, T>) {
      write_mapping(value);
    } else {
      Codec<T>::write(e_, context_, value);
    }
  }

  YAML::Emitter& e_;
  WriteContext context_;
};

/// `value` as a YAML document (its Serialize, block style, numbers with 17 digits), file paths
/// relative to `folder`.
template <typename T>
std::string yaml_document(const T& value, const std::filesystem::path& folder) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  YamlWriteArchive(e, {folder, true}).write_mapping(value);
  return std::string(e.c_str()) + "\n";
}

/// Writes yaml_document(value, file's folder) to `file`, atomically.
template <typename T>
void write_yaml_document(const std::filesystem::path& file, const T& value) {
  const std::string text = yaml_document(value, file.parent_path());
  write_file_atomically(file, [&](std::ostream& out) { out << text; });
}

}  // namespace sightline::apps::internal
