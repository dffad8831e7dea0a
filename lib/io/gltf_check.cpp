// SPDX-License-Identifier: GPL-3.0-or-later
// glTF 2.0 checked before assimp reads it: the JSON syntax, then the parts of the schema a
// triangle mesh depends on, each fault named by its line and column in the JSON text.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/mesh_check.h"

#include "common/input.h"

namespace workspan {
namespace {

/// A JSON value and where it starts in the text (nlohmann's parser keeps no positions).
struct Json {
  enum class Kind { Null, Bool, Number, String, Array, Object };
  Kind kind = Kind::Null;
  double number = 0;
  std::string text;         // String
  std::vector<Json> items;  // Array
  // Object: member names and values, in file order (two vectors: a vector of pairs of
  // std::string and the incomplete Json does not compile with clang and libstdc++).
  std::vector<std::string> keys;
  std::vector<Json> values;
  std::size_t offset = 0;  // byte offset of the value's start

  const Json* find(std::string_view key) const {
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &values[i];
    return nullptr;
  }
};

/// The JSON text of a .gltf file or of a GLB's JSON chunk, and how to name a place in it.
struct Source {
  const std::filesystem::path& path;
  std::string_view text;
  bool glb = false;

  [[noreturn]] void fail(std::size_t offset, const std::string& what,
                         const std::string& fix = detail::kMeshFix) const {
    offset = std::min(offset, text.size());
    std::size_t line = 1, line_start = 0;
    for (std::size_t i = 0; i < offset; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    const std::size_t column = offset - line_start + 1;
    if (!glb) detail::fail_at(path, line, column, what, fix);
    throw InputError(path.string() + ": JSON chunk " + std::to_string(line) + ":" +
                     std::to_string(column) + ": " + what + "; " + fix);
  }
};

class JsonParser {
 public:
  explicit JsonParser(const Source& source) : src_(source), s_(source.text) {}

  Json document() {
    skip_space();
    if (at_ == s_.size()) src_.fail(at_, "the file holds no JSON (empty)");
    Json root = value(0);
    skip_space();
    if (at_ != s_.size()) src_.fail(at_, "unexpected text after the end of the JSON object");
    return root;
  }

 private:
  static constexpr int kMaxDepth = 256;

  void skip_space() {
    while (at_ < s_.size() &&
           (s_[at_] == ' ' || s_[at_] == '\t' || s_[at_] == '\n' || s_[at_] == '\r'))
      ++at_;
  }

  [[noreturn]] void unexpected(const std::string& expected) const {
    if (at_ >= s_.size()) src_.fail(at_, "the JSON ends early (truncated?): expected " + expected);
    src_.fail(at_, "expected " + expected + ", found '" + std::string(1, s_[at_]) + "'");
  }

  Json value(int depth) {
    if (depth > kMaxDepth)
      src_.fail(at_, "JSON nested more than " + std::to_string(kMaxDepth) + " levels deep");
    skip_space();
    Json v;
    v.offset = at_;
    if (at_ >= s_.size()) unexpected("a value");
    const char c = s_[at_];
    if (c == '{') {
      v.kind = Json::Kind::Object;
      ++at_;
      skip_space();
      if (at_ < s_.size() && s_[at_] == '}') {
        ++at_;
        return v;
      }
      for (;;) {
        skip_space();
        if (at_ >= s_.size() || s_[at_] != '"') unexpected("a quoted member name");
        std::string key = string();
        skip_space();
        if (at_ >= s_.size() || s_[at_] != ':') unexpected("':' after a member name");
        ++at_;
        Json member = value(depth + 1);
        v.keys.push_back(std::move(key));
        v.values.push_back(std::move(member));
        skip_space();
        if (at_ < s_.size() && s_[at_] == ',') {
          ++at_;
          continue;
        }
        if (at_ < s_.size() && s_[at_] == '}') {
          ++at_;
          return v;
        }
        unexpected("',' or '}'");
      }
    }
    if (c == '[') {
      v.kind = Json::Kind::Array;
      ++at_;
      skip_space();
      if (at_ < s_.size() && s_[at_] == ']') {
        ++at_;
        return v;
      }
      for (;;) {
        v.items.push_back(value(depth + 1));
        skip_space();
        if (at_ < s_.size() && s_[at_] == ',') {
          ++at_;
          continue;
        }
        if (at_ < s_.size() && s_[at_] == ']') {
          ++at_;
          return v;
        }
        unexpected("',' or ']'");
      }
    }
    if (c == '"') {
      v.kind = Json::Kind::String;
      v.text = string();
      return v;
    }
    for (const auto& [word, kind] :
         {std::pair{"true", Json::Kind::Bool}, std::pair{"false", Json::Kind::Bool},
          std::pair{"null", Json::Kind::Null}}) {
      if (s_.substr(at_, std::strlen(word)) == word) {
        at_ += std::strlen(word);
        v.kind = kind;
        return v;
      }
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = Json::Kind::Number;
      v.number = number();
      return v;
    }
    unexpected("a value");
  }

  bool digit() const { return at_ < s_.size() && s_[at_] >= '0' && s_[at_] <= '9'; }

  double number() {
    const std::size_t start = at_;
    if (s_[at_] == '-') ++at_;
    if (!digit()) unexpected("a digit");
    if (s_[at_] == '0') {
      ++at_;
    } else {
      while (digit()) ++at_;
    }
    if (at_ < s_.size() && s_[at_] == '.') {
      ++at_;
      if (!digit()) unexpected("a digit after '.'");
      while (digit()) ++at_;
    }
    if (at_ < s_.size() && (s_[at_] == 'e' || s_[at_] == 'E')) {
      ++at_;
      if (at_ < s_.size() && (s_[at_] == '+' || s_[at_] == '-')) ++at_;
      if (!digit()) unexpected("a digit in the exponent");
      while (digit()) ++at_;
    }
    double x = 0;
    const std::from_chars_result r = std::from_chars(s_.data() + start, s_.data() + at_, x);
    if (r.ec != std::errc() || !std::isfinite(x)) {
      src_.fail(start,
                "the number '" + std::string(s_.substr(start, at_ - start)) + "' is out of range");
    }
    return x;
  }

  static void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::uint32_t hex4() {
    std::uint32_t cp = 0;
    for (int k = 0; k < 4; ++k, ++at_) {
      if (at_ >= s_.size() || !std::isxdigit(static_cast<unsigned char>(s_[at_])))
        unexpected("four hexadecimal digits after \\u");
      const char h = s_[at_];
      cp = cp * 16 + static_cast<std::uint32_t>(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
    }
    return cp;
  }

  std::string string() {
    std::string out;
    ++at_;  // the opening quote
    for (;;) {
      if (at_ >= s_.size()) unexpected("the closing '\"' of a string");
      const char c = s_[at_];
      if (c == '"') {
        ++at_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20)
        src_.fail(at_, "a control character inside a string", "escape it (\\n, \\t, \\u00XX)");
      if (c != '\\') {
        out += c;
        ++at_;
        continue;
      }
      ++at_;
      if (at_ >= s_.size()) unexpected("an escape after '\\'");
      const char e = s_[at_++];
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case '/':
          out += '/';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          std::uint32_t cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && s_.substr(at_, 2) == "\\u") {
            at_ += 2;
            const std::uint32_t low = hex4();
            if (low >= 0xDC00 && low < 0xE000)
              cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          }
          append_utf8(out, cp);
          break;
        }
        default:
          --at_;
          unexpected("one of \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX");
      }
    }
  }

  const Source& src_;
  std::string_view s_;
  std::size_t at_ = 0;
};

constexpr long long kMaxSize = 1LL << 53;  // integers a JSON double holds exactly

/// What a glTF 2.0 triangle mesh needs of the document.
class GltfCheck {
 public:
  GltfCheck(const Source& src, const Json& root, const std::filesystem::path& path,
            std::optional<std::string_view> glb_bin)
      : src_(src), root_(root), path_(path), glb_bin_(glb_bin) {}

  void run() {
    if (root_.kind != Json::Kind::Object)
      src_.fail(root_.offset, "a glTF file holds one JSON object");
    const Json& asset = member(root_, "asset", "the file");
    if (asset.kind != Json::Kind::Object) src_.fail(asset.offset, "\"asset\" is not an object");
    const Json& version = member(asset, "version", "\"asset\"");
    if (version.kind != Json::Kind::String)
      src_.fail(version.offset, "\"asset.version\" is not a string such as \"2.0\"");
    if (version.text.rfind("1", 0) == 0) return;  // glTF 1.0: assimp's own reader
    if (version.text.rfind("2.", 0) != 0) {
      src_.fail(version.offset, "glTF version \"" + version.text + "\" is not supported",
                "re-export the file as glTF 2.0");
    }
    for (const char* name : {"buffers", "bufferViews", "accessors", "meshes", "nodes", "scenes"})
      arrays_.emplace_back(name, &checked_array(name));
    check_buffers();
    check_buffer_views();
    check_meshes();
    check_nodes_and_scenes();
  }

 private:
  static const Json& empty_array() {
    static const Json a = [] {
      Json j;
      j.kind = Json::Kind::Array;
      return j;
    }();
    return a;
  }

  const Json& member(const Json& object, std::string_view key, const std::string& owner) const {
    const Json* v = object.find(key);
    if (v == nullptr) src_.fail(object.offset, owner + " has no \"" + std::string(key) + "\"");
    return *v;
  }

  /// A top-level array of objects (empty when absent), checked once in run().
  const Json& checked_array(const char* name) const {
    const Json* a = root_.find(name);
    if (a == nullptr) return empty_array();
    if (a->kind != Json::Kind::Array)
      src_.fail(a->offset, std::string("\"") + name + "\" is not an array");
    for (std::size_t i = 0; i < a->items.size(); ++i) {
      if (a->items[i].kind != Json::Kind::Object)
        src_.fail(a->items[i].offset,
                  std::string(name) + "[" + std::to_string(i) + "] is not an object");
    }
    return *a;
  }

  const Json& top_level(std::string_view name) const {
    for (const auto& [n, a] : arrays_)
      if (n == name) return *a;
    return empty_array();
  }

  long long integer(const Json& v, const std::string& what, long long lo, long long hi) const {
    if (v.kind != Json::Kind::Number || v.number != std::floor(v.number) || v.number < lo ||
        v.number > hi) {
      src_.fail(v.offset, what + " must be a whole number from " + std::to_string(lo) + " to " +
                              std::to_string(hi));
    }
    return static_cast<long long>(v.number);
  }

  long long optional_integer(const Json& object, std::string_view key, const std::string& owner,
                             long long fallback, long long lo, long long hi) const {
    const Json* v = object.find(key);
    return v == nullptr ? fallback : integer(*v, owner + "." + std::string(key), lo, hi);
  }

  /// An index into a top-level array; the element's position.
  std::size_t index(const Json& v, const std::string& what, const char* array) const {
    const auto n = static_cast<long long>(top_level(array).items.size());
    if (n == 0) {
      src_.fail(v.offset, what + " refers to " + array + ", but the file has none");
    }
    return static_cast<std::size_t>(integer(v, what + " (an index into " + array + ")", 0, n - 1));
  }

  static std::string at(const char* array, std::size_t i) {
    return std::string(array) + "[" + std::to_string(i) + "]";
  }

  // ---- buffers and buffer views --------------------------------------------------------

  struct Buffer {
    long long length = 0;
    std::filesystem::path file;       // an external .bin, read when an index accessor needs it
    std::optional<std::string> data;  // decoded data URI, or the file once read
    bool glb_bin = false;             // the GLB's BIN chunk
  };
  struct View {
    std::size_t buffer = 0;
    long long offset = 0, length = 0, stride = 0;
  };

  static std::optional<std::string> base64(std::string_view s) {
    std::string out;
    std::uint32_t acc = 0;
    int bits = 0;
    for (const char c : s) {
      int v = -1;
      if (c >= 'A' && c <= 'Z') v = c - 'A';
      if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
      if (c >= '0' && c <= '9') v = c - '0' + 52;
      if (c == '+' || c == '-') v = 62;
      if (c == '/' || c == '_') v = 63;
      if (c == '=') break;
      if (v < 0) return std::nullopt;
      acc = (acc << 6) | static_cast<std::uint32_t>(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out += static_cast<char>((acc >> bits) & 0xFF);
      }
    }
    return out;
  }

  static std::string percent_decoded(const std::string& uri) {
    std::string out;
    for (std::size_t i = 0; i < uri.size(); ++i) {
      if (uri[i] == '%' && i + 2 < uri.size() &&
          std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
          std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
        out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
        i += 2;
      } else {
        out += uri[i];
      }
    }
    return out;
  }

  void check_buffers() {
    const Json& buffers = top_level("buffers");
    for (std::size_t i = 0; i < buffers.items.size(); ++i) {
      const Json& b = buffers.items[i];
      const std::string name = at("buffers", i);
      Buffer buffer;
      buffer.length = integer(member(b, "byteLength", name), name + ".byteLength", 1, kMaxSize);
      const Json* uri = b.find("uri");
      long long available = 0;
      if (uri == nullptr) {
        if (i != 0 || !glb_bin_) {
          src_.fail(b.offset,
                    name + " has no \"uri\" (only a .glb file's first buffer may omit it)",
                    "give the buffer a uri");
        }
        buffer.glb_bin = true;
        available = static_cast<long long>(glb_bin_->size());
      } else if (uri->kind != Json::Kind::String) {
        src_.fail(uri->offset, name + ".uri is not a string");
      } else if (uri->text.rfind("data:", 0) == 0) {
        const std::size_t comma = uri->text.find(";base64,");
        if (comma == std::string::npos) {
          src_.fail(uri->offset, name + ".uri is a data URI without ';base64,'",
                    "embed the data as base64");
        }
        // assimp decodes only these two media types; any other it reads as raw bytes.
        const std::string media = uri->text.substr(5, comma - 5);
        if (media != "application/octet-stream" && media != "application/gltf-buffer") {
          src_.fail(uri->offset, name + ".uri is a data URI of type '" + media + "'",
                    "embed the data as 'data:application/octet-stream;base64,...'");
        }
        buffer.data = base64(std::string_view(uri->text).substr(comma + 8));
        if (!buffer.data)
          src_.fail(uri->offset, name + ".uri holds characters that are not base64");
        available = static_cast<long long>(buffer.data->size());
      } else {
        buffer.file = path_.parent_path() / percent_decoded(uri->text);
        std::error_code ec;
        if (!std::filesystem::is_regular_file(buffer.file, ec)) {
          src_.fail(uri->offset,
                    name + ".uri names '" + buffer.file.string() + "', which does not exist",
                    "keep the .bin file beside the .gltf");
        }
        check_input_file(buffer.file, "glTF buffer");  // a size limit: no sparse 3 GB buffer
        available = static_cast<long long>(std::filesystem::file_size(buffer.file, ec));
      }
      if (available < buffer.length) {
        src_.fail(member(b, "byteLength", name).offset,
                  name + " declares " + std::to_string(buffer.length) +
                      " bytes but its data holds " + std::to_string(available));
      }
      buffers_.push_back(std::move(buffer));
    }
  }

  /// Buffer i's bytes (at least its byteLength, as check_buffers made sure).
  std::string_view buffer_bytes(std::size_t i) {
    Buffer& b = buffers_[i];
    if (b.glb_bin) return *glb_bin_;
    if (!b.data) {
      std::ifstream in(b.file, std::ios::binary);
      b.data = std::string(std::istreambuf_iterator<char>(in), {});
      if (static_cast<long long>(b.data->size()) < b.length)
        throw InputError("cannot read '" + b.file.string() + "'; check its permissions");
    }
    return *b.data;
  }

  void check_buffer_views() {
    const Json& views = top_level("bufferViews");
    for (std::size_t i = 0; i < views.items.size(); ++i) {
      const Json& v = views.items[i];
      const std::string name = at("bufferViews", i);
      View view;
      view.buffer = index(member(v, "buffer", name), name + ".buffer", "buffers");
      view.offset = optional_integer(v, "byteOffset", name, 0, 0, kMaxSize);
      const Json& length = member(v, "byteLength", name);
      view.length = integer(length, name + ".byteLength", 1, kMaxSize);
      view.stride = optional_integer(v, "byteStride", name, 0, 4, 252);
      const long long buffer_length = buffers_[view.buffer].length;
      if (view.offset + view.length > buffer_length) {
        src_.fail(length.offset, name + " spans bytes " + std::to_string(view.offset) + " to " +
                                     std::to_string(view.offset + view.length) + " of buffer " +
                                     std::to_string(view.buffer) + ", which has " +
                                     std::to_string(buffer_length));
      }
      views_.push_back(view);
    }
  }

  // ---- accessors and meshes ------------------------------------------------------------

  struct Accessor {
    long long count = 0;
    int component_type = 0;
    std::optional<std::size_t> view;  // none: all zeros (or sparse)
    long long offset = 0, stride = 0;
    bool sparse = false;
  };

  static int components(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4" || type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
  }

  static int component_size(long long type) {
    switch (type) {
      case 5120:
      case 5121:
        return 1;
      case 5122:
      case 5123:
        return 2;
      case 5125:
      case 5126:
        return 4;
      default:
        return 0;
    }
  }

  /// Accessor `ref` as used by `what`, which needs `type` and one of `component_types`.
  Accessor accessor(const Json& ref, const std::string& what, const char* type,
                    std::initializer_list<int> component_types, const char* needs) {
    const std::size_t i = index(ref, what, "accessors");
    const Json& a = top_level("accessors").items[i];
    const std::string name = at("accessors", i);
    Accessor out;
    const Json& ct = member(a, "componentType", name);
    out.component_type = static_cast<int>(integer(ct, name + ".componentType", 5120, 5126));
    if (component_size(out.component_type) == 0)
      src_.fail(ct.offset, name + ".componentType " + std::to_string(out.component_type) +
                               " is not a glTF component type (5120-5123, 5125, 5126)");
    const Json& t = member(a, "type", name);
    if (t.kind != Json::Kind::String || components(t.text) == 0)
      src_.fail(t.offset, name + ".type is not SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4");
    if (t.text != type || std::find(component_types.begin(), component_types.end(),
                                    out.component_type) == component_types.end()) {
      src_.fail(t.offset, what + " needs " + needs + ", but " + name + " is " + t.text +
                              " of component type " + std::to_string(out.component_type));
    }
    const Json& count = member(a, "count", name);
    out.count = integer(count, name + ".count", 1, kMaxSize);
    out.offset = optional_integer(a, "byteOffset", name, 0, 0, kMaxSize);
    out.sparse = a.find("sparse") != nullptr;
    const Json* v = a.find("bufferView");
    if (v == nullptr && !out.sparse) {
      src_.fail(a.offset, name + " (" + what + ") has no \"bufferView\"",
                "give it one: assimp reads no accessor without data");
    }
    if (v != nullptr) {
      out.view = index(*v, name + ".bufferView", "bufferViews");
      const View& view = views_[*out.view];
      const long long element = components(t.text) * component_size(out.component_type);
      out.stride = view.stride != 0 ? view.stride : element;
      const long long end = out.offset + out.stride * (out.count - 1) + element;
      if (end > view.length) {
        src_.fail(count.offset, name + " needs " + std::to_string(end) + " bytes of bufferViews[" +
                                    std::to_string(*out.view) + "], which has " +
                                    std::to_string(view.length));
      }
    }
    return out;
  }

  /// Every index of `indices` below `vertices`, read from the buffer.
  void check_index_values(const Accessor& indices, const Json& ref, const std::string& what,
                          long long vertices) {
    if (!indices.view || indices.sparse) return;
    const View& view = views_[*indices.view];
    const std::string_view bytes = buffer_bytes(view.buffer);
    const int size = component_size(indices.component_type);
    for (long long k = 0; k < indices.count; ++k) {
      const auto at_byte =
          static_cast<std::size_t>(view.offset + indices.offset + k * indices.stride);
      std::uint32_t value = 0;
      for (int b = size - 1; b >= 0; --b)
        value =
            (value << 8) | static_cast<unsigned char>(bytes[at_byte + static_cast<std::size_t>(b)]);
      if (value >= static_cast<std::uint64_t>(vertices)) {
        src_.fail(ref.offset, what + ": index " + std::to_string(k) + " is " +
                                  std::to_string(value) + ", past the " + std::to_string(vertices) +
                                  " vertices of its POSITION");
      }
    }
  }

  void check_meshes() {
    const Json& meshes = top_level("meshes");
    for (std::size_t m = 0; m < meshes.items.size(); ++m) {
      const std::string mesh_name = at("meshes", m);
      const Json& primitives = member(meshes.items[m], "primitives", mesh_name);
      if (primitives.kind != Json::Kind::Array || primitives.items.empty())
        src_.fail(primitives.offset, mesh_name + ".primitives is not a non-empty array");
      for (std::size_t p = 0; p < primitives.items.size(); ++p) {
        const Json& prim = primitives.items[p];
        const std::string name = mesh_name + ".primitives[" + std::to_string(p) + "]";
        if (prim.kind != Json::Kind::Object) src_.fail(prim.offset, name + " is not an object");
        const Json& attributes = member(prim, "attributes", name);
        if (attributes.kind != Json::Kind::Object)
          src_.fail(attributes.offset, name + ".attributes is not an object");
        const Json& position_ref = member(attributes, "POSITION", name + ".attributes");
        const Accessor position = accessor(position_ref, name + ".attributes.POSITION", "VEC3",
                                           {5126}, "VEC3 of floats (5126)");
        const long long mode = optional_integer(prim, "mode", name, 4, 0, 6);
        // assimp makes count - 1 segments of a line strip or loop and count - 2 triangles of a
        // triangle strip or fan, unsigned: one vertex too few asked for 4e9 faces
        // (tests/fuzz/crashes/glb/).
        const long long fewest = mode == 2 || mode == 3 ? 2 : mode == 5 || mode == 6 ? 3 : 0;
        const auto check_count = [&](long long count, const Json& at, const std::string& what) {
          if (count < fewest) {
            src_.fail(at.offset, what + " has " + std::to_string(count) + " elements; mode " +
                                     std::to_string(mode) + " needs at least " +
                                     std::to_string(fewest));
          }
        };
        if (const Json* ref = prim.find("indices")) {
          const std::string what = name + ".indices";
          const Accessor indices = accessor(*ref, what, "SCALAR", {5121, 5123, 5125},
                                            "SCALAR unsigned bytes, shorts or ints");
          if (mode == 4 && indices.count % 3 != 0) {
            src_.fail(ref->offset, what + " holds " + std::to_string(indices.count) +
                                       " indices, not a multiple of 3 for triangles");
          }
          check_count(indices.count, *ref, what);
          check_index_values(indices, *ref, what, position.count);
        } else {
          check_count(position.count, position_ref, name + ".attributes.POSITION");
          if (mode == 4 && position.count % 3 != 0) {
            src_.fail(position_ref.offset, name + " has no indices and " +
                                               std::to_string(position.count) +
                                               " vertices, not a multiple of 3 for triangles");
          }
        }
      }
    }
  }

  // ---- nodes and scenes ----------------------------------------------------------------

  void check_nodes_and_scenes() {
    const Json& nodes = top_level("nodes");
    std::vector<long long> parent(nodes.items.size(), -1);
    for (std::size_t n = 0; n < nodes.items.size(); ++n) {
      const Json& node = nodes.items[n];
      const std::string name = at("nodes", n);
      if (const Json* mesh = node.find("mesh")) index(*mesh, name + ".mesh", "meshes");
      const Json* children = node.find("children");
      if (children == nullptr) continue;
      if (children->kind != Json::Kind::Array)
        src_.fail(children->offset, name + ".children is not an array");
      for (const Json& c : children->items) {
        const std::size_t child = index(c, name + ".children", "nodes");
        if (parent[child] >= 0 || child == n) {
          src_.fail(c.offset, "node " + std::to_string(child) +
                                  " is a child twice (or of "
                                  "itself); glTF nodes form trees");
        }
        parent[child] = static_cast<long long>(n);
      }
    }
    // One parent each; a chain of parents longer than the node count is a cycle.
    for (std::size_t n = 0; n < nodes.items.size(); ++n) {
      long long up = parent[n];
      for (std::size_t steps = 0; up >= 0; ++steps, up = parent[static_cast<std::size_t>(up)]) {
        if (steps > nodes.items.size())
          src_.fail(nodes.items[n].offset,
                    at("nodes", n) + " is its own ancestor; glTF nodes form trees");
      }
    }
    const Json& scenes = top_level("scenes");
    for (std::size_t s = 0; s < scenes.items.size(); ++s) {
      const Json* list = scenes.items[s].find("nodes");
      if (list == nullptr) continue;
      if (list->kind != Json::Kind::Array)
        src_.fail(list->offset, at("scenes", s) + ".nodes is not an array");
      for (const Json& n : list->items) index(n, at("scenes", s) + ".nodes", "nodes");
    }
    if (const Json* scene = root_.find("scene")) index(*scene, "\"scene\"", "scenes");
  }

  const Source& src_;
  const Json& root_;
  const std::filesystem::path& path_;
  std::optional<std::string_view> glb_bin_;
  std::vector<std::pair<std::string_view, const Json*>> arrays_;  // the checked top-level arrays
  std::vector<Buffer> buffers_;
  std::vector<View> views_;
};

std::uint32_t le32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int b = 3; b >= 0; --b)
    v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(b)]);
  return v;
}

[[noreturn]] void fail_byte(const std::filesystem::path& path, std::size_t byte,
                            const std::string& what) {
  throw InputError(path.string() + ": byte " + std::to_string(byte) + ": " + what);
}

}  // namespace

void check_gltf(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // the reader itself reports an unreadable file
  const std::string file(std::istreambuf_iterator<char>(in), {});
  const std::string_view all(file);
  std::string_view json = all;
  std::optional<std::string_view> bin;
  const bool glb = path.extension() == ".glb" || path.extension() == ".GLB";
  if (glb) {
    // The GLB container: a 12-byte header (magic, version, length), a JSON chunk, and an
    // optional BIN chunk, each chunk a length, a type and its bytes.
    if (all.size() < 12 || all.substr(0, 4) != "glTF")
      fail_byte(path, 0, "not a GLB file (it does not start with 'glTF'); re-export it as .glb");
    if (le32(all, 4) == 1) {
      // glTF 1.0 binary: assimp's own reader, which allocates the content length it is given
      // before it looks at the file (a 57-byte file asked for 4 GB: tests/fuzz/crashes/glb/).
      // Header: magic, version, length, content length, content format (0: JSON).
      if (all.size() < 20) fail_byte(path, all.size(), "the GLB 1.0 header is truncated");
      if (le32(all, 8) != all.size()) {
        fail_byte(path, 8,
                  "the header gives a length of " + std::to_string(le32(all, 8)) +
                      " bytes but the file has " + std::to_string(all.size()) + " (truncated?)");
      }
      if (le32(all, 12) > all.size() - 20)
        fail_byte(path, 12, "the GLB 1.0 content runs past the end of the file");
      if (le32(all, 16) != 0) fail_byte(path, 16, "the GLB 1.0 content format is not 0 (JSON)");
      return;
    }
    if (le32(all, 4) != 2)
      fail_byte(path, 4, "GLB version " + std::to_string(le32(all, 4)) + " is not 2; re-export it");
    if (le32(all, 8) != all.size()) {
      fail_byte(path, 8,
                "the header gives a length of " + std::to_string(le32(all, 8)) +
                    " bytes but the file has " + std::to_string(all.size()) + " (truncated?)");
    }
    std::size_t chunk = 12;
    if (all.size() < chunk + 8 || le32(all, chunk + 4) != 0x4E4F534Au)
      fail_byte(path, chunk, "the first chunk is not the JSON chunk");
    const std::size_t json_length = le32(all, chunk);
    if (json_length > all.size() - chunk - 8)
      fail_byte(path, chunk, "the JSON chunk runs past the end of the file");
    json = all.substr(chunk + 8, json_length);
    chunk += 8 + json_length;
    if (all.size() >= chunk + 8) {
      const std::size_t bin_length = le32(all, chunk);
      if (le32(all, chunk + 4) != 0x004E4942u)
        fail_byte(path, chunk + 4, "the second chunk is not BIN");
      if (bin_length > all.size() - chunk - 8)
        fail_byte(path, chunk, "the BIN chunk runs past the end of the file");
      bin = all.substr(chunk + 8, bin_length);
    }
  }
  const Source source{path, json, glb};
  const Json root = JsonParser(source).document();
  GltfCheck(source, root, path, bin).run();
}

}  // namespace workspan
