#include "mesh_readers.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"

namespace onlinesurg::sim::detail {
namespace {

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

/// A PLY scalar type and its size in bytes (the header names both spellings, e.g. uchar/uint8).
struct PlyType {
  enum Kind { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 } kind;
  int bytes;
};

struct PlyProperty {
  std::string name;
  PlyType type{};
  bool is_list = false;
  PlyType count_type{};  ///< for lists
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
};

bool parse_type(const std::string& word, PlyType& type) {
  static const std::unordered_map<std::string, PlyType> kTypes = {
      {"char", {PlyType::kInt8, 1}},      {"int8", {PlyType::kInt8, 1}},
      {"uchar", {PlyType::kUint8, 1}},    {"uint8", {PlyType::kUint8, 1}},
      {"short", {PlyType::kInt16, 2}},    {"int16", {PlyType::kInt16, 2}},
      {"ushort", {PlyType::kUint16, 2}},  {"uint16", {PlyType::kUint16, 2}},
      {"int", {PlyType::kInt32, 4}},      {"int32", {PlyType::kInt32, 4}},
      {"uint", {PlyType::kUint32, 4}},    {"uint32", {PlyType::kUint32, 4}},
      {"float", {PlyType::kFloat32, 4}},  {"float32", {PlyType::kFloat32, 4}},
      {"double", {PlyType::kFloat64, 8}}, {"float64", {PlyType::kFloat64, 8}}};
  const auto it = kTypes.find(word);
  if (it == kTypes.end()) return false;
  type = it->second;
  return true;
}

/// Reads the header lines up to `end_header`; every claim is checked before anything is allocated.
PlyHeader parse_header(const std::string& bytes, const std::string& source) {
  constexpr std::size_t kMaxHeaderBytes = 1 << 16;
  const std::size_t end = bytes.find("end_header");
  if (bytes.compare(0, 3, "ply") != 0 || end == std::string::npos || end > kMaxHeaderBytes)
    throw InputError(source,
                     "not a PLY file (no 'ply' ... 'end_header' header in the first 64 KiB)");
  std::size_t body = bytes.find('\n', end);
  if (body == std::string::npos) throw InputError(source, "PLY header without a body");
  PlyHeader header;
  header.body_offset = body + 1;
  std::istringstream lines(bytes.substr(0, end));
  std::string line;
  bool has_format = false;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    const std::string where = "PLY header line " + std::to_string(line_number) + ": ";
    if (keyword.empty() || keyword == "ply" || keyword == "comment" || keyword == "obj_info") {
      continue;
    } else if (keyword == "format") {
      std::string name, version;
      words >> name >> version;
      if (version != "1.0") throw InputError(source, where + "PLY version must be 1.0");
      if (name == "ascii")
        header.format = PlyFormat::kAscii;
      else if (name == "binary_little_endian")
        header.format = PlyFormat::kBinaryLittleEndian;
      else if (name == "binary_big_endian")
        header.format = PlyFormat::kBinaryBigEndian;
      else
        throw InputError(source, where + "unknown format '" + name + "'");
      has_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      std::string count;
      words >> element.name >> count;
      const auto [ptr, ec] =
          std::from_chars(count.data(), count.data() + count.size(), element.count);
      if (element.name.empty() || ec != std::errc() || ptr != count.data() + count.size())
        throw InputError(source, where + "element needs a name and a count");
      check_limit(element.count, input_limits().max_items, source, element.name + " count",
                  "max_items");
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) throw InputError(source, where + "property before any element");
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        property.is_list = true;
        if (!parse_type(count_type, property.count_type) || !parse_type(item_type, property.type) ||
            property.count_type.kind == PlyType::kFloat32 ||
            property.count_type.kind == PlyType::kFloat64)
          throw InputError(source, where + "bad list property types");
      } else if (!parse_type(type, property.type)) {
        throw InputError(source, where + "unknown property type '" + type + "'");
      }
      words >> property.name;
      if (property.name.empty()) throw InputError(source, where + "property without a name");
      header.elements.back().properties.push_back(std::move(property));
    } else {
      throw InputError(source, where + "unknown keyword '" + keyword + "'");
    }
  }
  if (!has_format) throw InputError(source, "PLY header without a format line");
  return header;
}

/// Reads the values of the body, as text tokens or binary numbers, never past its end.
class PlyBody {
 public:
  PlyBody(const std::string& bytes, std::size_t offset, PlyFormat format, std::string source)
      : bytes_(bytes), pos_(offset), format_(format), source_(std::move(source)) {}

  std::size_t remaining() const { return bytes_.size() - pos_; }

  double read(const PlyType& type) {
    return format_ == PlyFormat::kAscii ? read_text(type) : read_binary(type);
  }

 private:
  double read_text(const PlyType& type) {
    while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]))) ++pos_;
    const char* first = bytes_.data() + pos_;
    const char* last = bytes_.data() + bytes_.size();
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr == first) fail("a number");
    pos_ += static_cast<std::size_t>(ptr - first);
    if (type.kind != PlyType::kFloat32 && type.kind != PlyType::kFloat64 &&
        !(value == std::floor(value) && value >= lowest(type) && value <= highest(type)))
      fail("an integer of the property's type");
    return value;
  }

  double read_binary(const PlyType& type) {
    if (remaining() < static_cast<std::size_t>(type.bytes)) fail("more data (file truncated)");
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, static_cast<std::size_t>(type.bytes));
    pos_ += static_cast<std::size_t>(type.bytes);
    const bool swap =
        (format_ == PlyFormat::kBinaryBigEndian) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(raw, raw + type.bytes);
    return decode(type, raw);
  }

  static double lowest(const PlyType& type) {
    switch (type.kind) {
      case PlyType::kInt8:
        return -128.0;
      case PlyType::kInt16:
        return -32768.0;
      case PlyType::kInt32:
        return -2147483648.0;
      default:
        return 0.0;
    }
  }

  static double highest(const PlyType& type) {
    switch (type.kind) {
      case PlyType::kInt8:
        return 127.0;
      case PlyType::kUint8:
        return 255.0;
      case PlyType::kInt16:
        return 32767.0;
      case PlyType::kUint16:
        return 65535.0;
      case PlyType::kInt32:
        return 2147483647.0;
      default:
        return 4294967295.0;
    }
  }

  static double decode(const PlyType& type, const unsigned char* raw) {
    switch (type.kind) {
      case PlyType::kInt8:
        return static_cast<double>(static_cast<std::int8_t>(raw[0]));
      case PlyType::kUint8:
        return raw[0];
      case PlyType::kInt16:
        return as<std::int16_t>(raw);
      case PlyType::kUint16:
        return as<std::uint16_t>(raw);
      case PlyType::kInt32:
        return as<std::int32_t>(raw);
      case PlyType::kUint32:
        return as<std::uint32_t>(raw);
      case PlyType::kFloat32:
        return as<float>(raw);
      case PlyType::kFloat64:
        return as<double>(raw);
    }
    return 0.0;
  }

  template <typename T>
  static double as(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  [[noreturn]] void fail(const char* expected) const {
    throw InputError(source_,
                     "PLY body at byte " + std::to_string(pos_) + ": expected " + expected);
  }

  const std::string& bytes_;
  std::size_t pos_;
  PlyFormat format_;
  std::string source_;
};

/// Smallest number of body bytes one instance of `element` takes, to check counts against the size.
std::uint64_t min_bytes(const PlyElement& element, PlyFormat format) {
  std::uint64_t bytes = 0;
  for (const PlyProperty& p : element.properties) {
    if (format == PlyFormat::kAscii)
      bytes += 2;  // a digit and a separator
    else
      bytes += static_cast<std::uint64_t>(p.is_list ? p.count_type.bytes : p.type.bytes);
  }
  return bytes;
}

int find_property(const PlyElement& element, std::initializer_list<const char*> names,
                  bool is_list) {
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    for (const char* name : names) {
      if (element.properties[i].name == name && element.properties[i].is_list == is_list)
        return static_cast<int>(i);
    }
  }
  return -1;
}

/// The corners of every face (lists of vertex indices) and the vertex positions, as in the file.
struct PlyData {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::vector<std::int64_t>> faces;
};

PlyData read_body(const std::string& bytes, const PlyHeader& header, const std::string& source) {
  PlyBody body(bytes, header.body_offset, header.format, source);
  PlyData data;
  for (const PlyElement& element : header.elements) {
    const std::uint64_t need = min_bytes(element, header.format);
    if (need > 0 && element.count > body.remaining() / need)
      throw InputError(source, "PLY element '" + element.name + "' claims " +
                                   std::to_string(element.count) + " entries, more than the " +
                                   std::to_string(body.remaining()) + " bytes of data hold");
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    const int xyz[3] = {find_property(element, {"x"}, false), find_property(element, {"y"}, false),
                        find_property(element, {"z"}, false)};
    const int corners = find_property(element, {"vertex_indices", "vertex_index"}, true);
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0))
      throw InputError(source, "PLY vertices need properties x, y and z");
    if (is_vertex) data.positions.reserve(element.count);
    if (is_face) data.faces.reserve(element.count);
    for (std::uint64_t n = 0; n < element.count; ++n) {
      Eigen::Vector3f position = Eigen::Vector3f::Zero();
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        const PlyProperty& p = element.properties[i];
        if (!p.is_list) {
          const double value = body.read(p.type);
          for (int axis = 0; axis < 3; ++axis) {
            if (static_cast<int>(i) == xyz[axis]) position[axis] = static_cast<float>(value);
          }
          continue;
        }
        const double count = body.read(p.count_type);
        if (!(count >= 0 && count <= static_cast<double>(body.remaining())))
          throw InputError(
              source, "PLY list of " + std::to_string(count) + " items does not fit in the file");
        std::vector<std::int64_t> items(static_cast<std::size_t>(count));
        for (auto& item : items) {
          // A list of floats may hold anything; only values an index can take are converted
          // (4.7e30 cast to int64 is undefined behaviour: fuzzer finding).
          const double value = body.read(p.type);
          if (!(value >= -9.0e18 && value <= 9.0e18))
            throw InputError(source, "PLY list item " + std::to_string(value) +
                                         " is outside the range of an index");
          item = static_cast<std::int64_t>(value);
        }
        if (is_face && static_cast<int>(i) == corners) data.faces.push_back(std::move(items));
      }
      if (is_vertex) data.positions.push_back(position);
    }
  }
  return data;
}

}  // namespace

namespace {

/// Triangles from polygons over `positions` (0-based indices), as assimp's import with
/// Triangulate + JoinIdenticalVertices made them: vertices in the order the faces first use them,
/// identical positions joined, unused vertices dropped (they would move fit_mesh's box), polygons
/// as fans (exact for the convex polygons of scanned meshes), points and lines skipped.
TriangleMesh build_mesh(const std::vector<Eigen::Vector3f>& positions,
                        const std::vector<std::vector<std::int64_t>>& faces,
                        const std::string& source) {
  TriangleMesh mesh;
  std::unordered_map<std::uint64_t, std::vector<int>> joined;  // position hash → mesh vertices
  std::vector<int> remap(positions.size(), -1);
  auto vertex_of = [&](std::int64_t index) {
    if (index < 0 || index >= static_cast<std::int64_t>(positions.size()))
      throw InputError(source, "a face index is outside the vertex list");
    int& mapped = remap[static_cast<std::size_t>(index)];
    if (mapped >= 0) return mapped;
    const Eigen::Vector3f& p = positions[static_cast<std::size_t>(index)];
    if (!p.allFinite()) throw InputError(source, "the mesh has a non-finite vertex");
    std::uint64_t key = 1469598103934665603ull;
    for (int k = 0; k < 3; ++k) key = (key ^ std::bit_cast<std::uint32_t>(p[k])) * 1099511628211ull;
    for (int candidate : joined[key]) {
      if (mesh.vertices[static_cast<std::size_t>(candidate)] == p) return mapped = candidate;
    }
    mapped = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(p);
    joined[key].push_back(mapped);
    return mapped;
  };
  for (const auto& face : faces) {
    for (std::size_t k = 2; k < face.size(); ++k) {
      const int a = vertex_of(face[0]), b = vertex_of(face[k - 1]), c = vertex_of(face[k]);
      mesh.triangles.emplace_back(a, b, c);
    }
  }
  if (mesh.triangles.empty()) throw InputError(source, "the mesh holds no triangle");
  return mesh;
}

/// The next whitespace-separated token of `line` from `pos` (empty at the end).
std::string_view next_token(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
  const std::size_t start = pos;
  while (pos < line.size() && !std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
  return line.substr(start, pos - start);
}

bool parse_double(std::string_view token, double& value) {
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

/// Three coordinates from `pos` on; false when they are not three numbers.
bool parse_position(std::string_view line, std::size_t& pos, Eigen::Vector3f& p) {
  for (int k = 0; k < 3; ++k) {
    double value = 0.0;
    if (!parse_double(next_token(line, pos), value)) return false;
    p[k] = static_cast<float>(value);
  }
  return true;
}

std::string line_error(std::size_t line_number, const char* what) {
  return onlinesurg::detail::concat("line ", line_number, ": ", what);
}

/// One line of an OBJ or ASCII STL file (without its end of line), read token by token; its errors
/// name the file and the line.
struct TextLine {
  std::string_view text;
  std::size_t pos = 0;     ///< where the next token starts
  std::size_t number = 0;  ///< 1-based
  const std::string& source;

  std::string_view next() { return next_token(text, pos); }
  /// The three coordinates that follow; throws InputError naming the line unless there are.
  Eigen::Vector3f position() {
    Eigen::Vector3f p;
    if (!parse_position(text, pos, p)) fail("a vertex needs three numbers");
    return p;
  }
  [[noreturn]] void fail(const char* what) const {
    throw InputError(source, line_error(number, what));
  }
};

/// The text formats' one line loop: calls `visit(keyword, line)` for every line of `bytes`,
/// `keyword` its first token (empty for a blank line), `line` positioned just after it.
template <typename Visit>
void for_each_line(const std::string& bytes, const std::string& source, Visit&& visit) {
  std::size_t pos = 0, number = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    TextLine line{.text = std::string_view(bytes.data() + pos, end - pos),
                  .number = ++number,
                  .source = source};
    if (!line.text.empty() && line.text.back() == '\r') line.text.remove_suffix(1);
    const std::string_view keyword = line.next();
    visit(keyword, line);
    pos = end + 1;
  }
}

/// One corner of an OBJ face ("i", "i/t", "i//n", "i/t/n"; negative: from the end) as a 0-based
/// index into the `count` vertices read so far.
bool parse_obj_corner(std::string_view token, std::size_t count, std::int64_t& index) {
  const std::string_view number = token.substr(0, token.find('/'));
  long long i = 0;
  const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), i);
  if (ec != std::errc() || ptr != number.data() + number.size() || i == 0) return false;
  index = i > 0 ? i - 1 : static_cast<std::int64_t>(count) + i;
  return true;
}

void check_count(std::size_t count, const std::string& source, const char* what) {
  check_limit(count, input_limits().max_items, source, what, "max_items");
}

}  // namespace

TriangleMesh read_ply(const std::string& bytes, const std::string& source) {
  const PlyHeader header = parse_header(bytes, source);
  const PlyData data = read_body(bytes, header, source);
  return build_mesh(data.positions, data.faces, source);
}

TriangleMesh read_obj(const std::string& bytes, const std::string& source) {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::vector<std::int64_t>> faces;
  for_each_line(bytes, source, [&](std::string_view keyword, TextLine& line) {
    if (keyword == "v") {
      positions.push_back(line.position());
      check_count(positions.size(), source, "vertices");
    } else if (keyword == "f") {
      std::vector<std::int64_t> face;
      for (std::string_view t = line.next(); !t.empty(); t = line.next()) {
        std::int64_t index = 0;
        if (!parse_obj_corner(t, positions.size(), index))
          line.fail("a face corner is not a vertex index");
        face.push_back(index);
      }
      faces.push_back(std::move(face));
      check_count(faces.size(), source, "faces");
    }
    // Texture coordinates, normals, groups, materials, lines and points carry no surface.
  });
  return build_mesh(positions, faces, source);
}

TriangleMesh read_stl(const std::string& bytes, const std::string& source) {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::vector<std::int64_t>> faces;
  auto add_triangle = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                          const Eigen::Vector3f& c) {
    const auto first = static_cast<std::int64_t>(positions.size());
    positions.insert(positions.end(), {a, b, c});
    faces.push_back({first, first + 1, first + 2});
    check_count(faces.size(), source, "triangles");
  };
  // Binary: an 80-byte header, a triangle count, 50 bytes a triangle. Some binary files start with
  // "solid" too, so the size decides.
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);  // little endian, as the format says
    if (std::endian::native == std::endian::big) count = __builtin_bswap32(count);
    if (bytes.size() == 84 + 50ull * count) {
      for (std::uint32_t t = 0; t < count; ++t) {
        const char* record = bytes.data() + 84 + 50ull * t + 12;  // after the normal
        Eigen::Vector3f corner[3];
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, record + 12 * k, 12);
          corner[k] = {xyz[0], xyz[1], xyz[2]};
        }
        add_triangle(corner[0], corner[1], corner[2]);
      }
      return build_mesh(positions, faces, source);
    }
  }
  if (bytes.compare(0, 5, "solid") != 0)
    throw InputError(source, "neither an ASCII STL ('solid ...') nor a binary STL of its size");
  std::vector<Eigen::Vector3f> loop;
  for_each_line(bytes, source, [&](std::string_view keyword, TextLine& line) {
    if (keyword == "vertex") {
      loop.push_back(line.position());
    } else if (keyword == "endloop") {
      if (loop.size() != 3) line.fail("a facet needs three vertices");
      add_triangle(loop[0], loop[1], loop[2]);
      loop.clear();
    }
  });
  return build_mesh(positions, faces, source);
}

}  // namespace onlinesurg::sim::detail
