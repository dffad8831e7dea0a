// SPDX-License-Identifier: GPL-3.0-or-later
// glTF 2.0 read in one pass (io/gltf.h): nlohmann-json's SAX parser builds a tree of the JSON
// that keeps where each value starts, the checks walk it and name every fault by its line and
// column, and the mesh is decoded from the accessors and nodes the checks accepted.
#include "io/gltf.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "common/format.h"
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

// ---- the JSON, with positions ----------------------------------------------------------

/// nlohmann's lexer reads the text through this iterator, which keeps in `*read` how many
/// bytes it has handed out. When a SAX event arrives, the lexer has read the event's token and
/// nothing after it, except after a number, whose end it finds by reading one byte more.
class CountingIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator() = default;
  CountingIterator(const char* at, const char* begin, std::size_t* read)
      : at_(at), begin_(begin), read_(read) {}

  reference operator*() const { return *at_; }
  CountingIterator& operator++() {
    ++at_;
    *read_ = static_cast<std::size_t>(at_ - begin_);
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const CountingIterator& other) const { return at_ == other.at_; }

 private:
  const char* at_ = nullptr;
  const char* begin_ = nullptr;
  std::size_t* read_ = nullptr;
};

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';  // JSON's whitespace
}

std::string shown(char c) {
  if (c >= 0x20 && c < 0x7F) return "'" + std::string(1, c) + "'";
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(c)));
  return std::string("byte ") + hex;
}

/// The SAX handler of nlohmann::json::sax_parse that builds the Json tree. A value starts at
/// the first byte after the previous token that is not blank, ',' or ':' (JSON puts nothing
/// else between tokens), so knowing where each token ends is enough; on a syntax error the same
/// bookkeeping says what the parser expected there.
class JsonBuilder {
 public:
  using json = nlohmann::json;

  explicit JsonBuilder(const Source& source) : src_(source), s_(source.text) {}

  Json document() {
    if (skip_blanks(0) == s_.size()) src_.fail(s_.size(), "the file holds no JSON (empty)");
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") {
      src_.fail(0, "the JSON starts with a byte order mark",
                "save it as UTF-8 without one (glTF forbids it)");
    }
    const char* begin = s_.data();
    json::sax_parse(CountingIterator(begin, begin, &read_),
                    CountingIterator(begin + s_.size(), begin, &read_), this);
    // nlohmann's lexer takes a NUL byte for the end of the text.
    const std::size_t rest = skip_blanks(root_end_);
    if (rest != s_.size()) src_.fail(rest, "unexpected text after the end of the JSON object");
    return std::move(root_);
  }

  // The SAX events (json_sax.hpp). Each returns true or throws InputError.
  bool null() { return scalar(Json::Kind::Null, read_); }
  bool boolean(bool) { return scalar(Json::Kind::Bool, read_); }
  bool number_integer(json::number_integer_t v) {
    // -0 is an integer to nlohmann; keep its sign as a double parser would.
    return number(v == 0 && s_[next_token()] == '-' ? -0.0 : static_cast<double>(v));
  }
  bool number_unsigned(json::number_unsigned_t v) { return number(static_cast<double>(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return number(v); }
  bool string(json::string_t& text) {
    Json& v = add(Json::Kind::String);
    v.text = std::move(text);
    done(read_);
    return true;
  }
  bool binary(json::binary_t&) { return true; }  // only the binary formats have it
  bool start_object(std::size_t) { return open(Json::Kind::Object); }
  bool key(json::string_t& name) {
    key_ = std::move(name);
    end_ = read_;
    last_ = Last::Key;
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(Json::Kind::Array); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
    syntax_error(position, e);
  }

 private:
  static constexpr std::size_t kMaxDepth = 256;
  // Values (objects, arrays, numbers, strings, ...) in one document. The geometry of a glTF
  // lies in its buffers; its JSON holds nodes, meshes, accessors and materials, a few values
  // each. A GLB placing a cube from 4,194,305 nodes (25 million values) grew this tree to 7.7
  // GB over 38 s before its vertex count was refused; at this limit the tree stays near 0.5 GB.
  static constexpr std::size_t kMaxValues = std::size_t{1} << 22;
  std::size_t values_ = 0;
  enum class Last { Open, Key, Value };  // the last event: '{' or '[', a member name, a value

  std::size_t skip_blanks(std::size_t i) const {
    while (i < s_.size() && is_blank(s_[i])) ++i;
    return i;
  }

  /// Where the token after the last event starts.
  std::size_t next_token() const {
    std::size_t i = end_;
    while (i < s_.size() && (is_blank(s_[i]) || s_[i] == ',' || s_[i] == ':')) ++i;
    return i;
  }

  /// The end of the number token at `i`: -? (0 | [1-9][0-9]*) (.[0-9]+)? ([eE][+-]?[0-9]+)?
  std::size_t number_end(std::size_t i) const {
    const auto digit = [&](std::size_t k) { return k < s_.size() && s_[k] >= '0' && s_[k] <= '9'; };
    if (i < s_.size() && s_[i] == '-') ++i;
    if (i < s_.size() && s_[i] == '0') {
      ++i;
    } else {
      while (digit(i)) ++i;
    }
    if (i < s_.size() && s_[i] == '.' && digit(i + 1)) {
      i += 2;
      while (digit(i)) ++i;
    }
    if (i < s_.size() && (s_[i] == 'e' || s_[i] == 'E')) {
      std::size_t k = i + 1;
      if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
      if (digit(k)) {
        i = k;
        while (digit(i)) ++i;
      }
    }
    return i;
  }

  /// A new value in the open array or object (or the root), starting at the next token.
  Json& add(Json::Kind kind) {
    const std::size_t start = next_token();
    if (stack_.size() > kMaxDepth)
      src_.fail(start, "JSON nested more than " + std::to_string(kMaxDepth) + " levels deep");
    if (++values_ > kMaxValues) {
      src_.fail(start,
                "the JSON holds more than " + std::to_string(kMaxValues) +
                    " values (objects, arrays, numbers, strings), more than workspan reads",
                "export the mesh with fewer nodes (one mesh, the scene flattened), or as PLY, "
                "OFF or STL");
    }
    Json v;
    v.kind = kind;
    v.offset = start;
    if (stack_.empty()) {
      root_ = std::move(v);
      return root_;
    }
    Json& parent = *stack_.back();
    if (parent.kind == Json::Kind::Array) {
      parent.items.push_back(std::move(v));
      return parent.items.back();
    }
    // A member named twice: nlohmann keeps the last, this tree's lookups (and assimp) the first
    // ("scene": 0, "scene": 5 read scene 0 without a word).
    if (!names_.back().insert(key_).second) {
      src_.fail(start, "member \"" + key_.substr(0, 40) +
                           "\" appears twice in one object, and JSON readers differ in which one "
                           "they take");
    }
    parent.keys.push_back(std::move(key_));
    parent.values.push_back(std::move(v));
    return parent.values.back();
  }

  /// The value just added ends at `end`.
  void done(std::size_t end) {
    end_ = end;
    last_ = Last::Value;
    if (stack_.empty()) root_end_ = end;
  }

  bool scalar(Json::Kind kind, std::size_t end) {
    add(kind);
    done(end);
    return true;
  }

  bool number(double x) {
    Json& v = add(Json::Kind::Number);
    v.number = x;
    done(number_end(v.offset));  // the lexer has read one byte past it
    return true;
  }

  bool open(Json::Kind kind) {
    Json& v = add(kind);
    stack_.push_back(&v);  // its parent's vectors do not grow while it is open
    names_.emplace_back();
    end_ = v.offset + 1;
    last_ = Last::Open;
    return true;
  }

  bool close() {
    const std::size_t at = next_token();  // the '}' or ']'
    stack_.pop_back();
    names_.pop_back();
    done(at + 1);
    return true;
  }

  /// The fault nlohmann reports at `position` (bytes read, the offending one included), named
  /// the way workspan names it: what was expected where the offending token starts.
  [[noreturn]] void syntax_error(std::size_t position, const nlohmann::detail::exception& e) {
    std::size_t at = skip_blanks(end_);
    const auto separator = [&](char c) {
      if (at < s_.size() && s_[at] == c) {
        at = skip_blanks(at + 1);
        return true;
      }
      return false;
    };
    std::string expected = "a value";
    if (stack_.empty()) {
      if (root_end_ > 0) src_.fail(at, "unexpected text after the end of the JSON object");
    } else if (stack_.back()->kind == Json::Kind::Array) {
      if (last_ == Last::Value && !separator(',')) expected = "',' or ']'";
    } else if (last_ == Last::Open) {
      expected = "a quoted member name";
    } else if (last_ == Last::Key) {
      if (!separator(':')) expected = "':' after a member name";
    } else {
      expected = separator(',') ? "a quoted member name" : "',' or '}'";
    }
    if (e.id == 406) {  // out_of_range: a number past a double's range
      src_.fail(at, "the number '" + std::string(s_.substr(at, number_end(at) - at)) +
                        "' is out of range");
    }
    const std::string what = e.what();
    const std::size_t last_read = what.find("; last read: '");
    if (last_read != std::string::npos) {
      // The lexer stopped inside the token at `at`, on the byte it read last.
      const std::size_t dash = what.rfind(" - ", last_read);
      const std::string lexer =
          dash == std::string::npos ? what : what.substr(dash + 3, last_read - dash - 3);
      lexer_error(std::max(at, position > 0 ? position - 1 : 0), at, lexer, expected);
    }
    if (at >= s_.size()) src_.fail(at, "the JSON ends early (truncated?): expected " + expected);
    src_.fail(at, "expected " + expected + ", found " + shown(s_[at]));
  }

  /// A malformed token starting at `start`; nlohmann's lexer stopped at `bad` saying `lexer`.
  [[noreturn]] void lexer_error(std::size_t bad, std::size_t start, const std::string& lexer,
                                const std::string& expected) const {
    const auto starts = [&](std::string_view prefix) { return lexer.rfind(prefix, 0) == 0; };
    const std::string early = bad >= s_.size() ? "the JSON ends early (truncated?): " : "";
    if (starts("invalid string: control character"))
      src_.fail(bad, "a control character inside a string", "escape it (\\n, \\t, \\u00XX)");
    if (starts("invalid string: missing closing quote"))
      src_.fail(bad, early + "expected the closing '\"' of a string");
    if (starts("invalid string: forbidden character after backslash"))
      src_.fail(bad, early + "expected one of \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX");
    if (starts("invalid string: '\\u' must be followed by 4 hex digits"))
      src_.fail(bad, early + "expected four hexadecimal digits after \\u");
    if (starts("invalid string: surrogate"))
      src_.fail(bad, early + "a \\u escape holds half of a UTF-16 surrogate pair");
    if (starts("invalid string: ill-formed UTF-8 byte"))
      src_.fail(bad, "a string holds a byte that is not UTF-8", "glTF text is UTF-8: re-export it");
    if (starts("invalid number;"))  // "invalid number; expected digit after '.'"
      src_.fail(bad, early + lexer.substr(std::strlen("invalid number; ")));
    if (start < s_.size() && (s_[start] == 't' || s_[start] == 'f' || s_[start] == 'n'))
      src_.fail(start, "expected " + expected + ", found a misspelt true, false or null");
    if (start >= s_.size())
      src_.fail(start, "the JSON ends early (truncated?): expected " + expected);
    src_.fail(start, "expected " + expected + ", found " + shown(s_[start]));
  }

  const Source& src_;
  std::string_view s_;
  std::size_t read_ = 0;      // bytes the lexer has read
  std::size_t end_ = 0;       // where the token of the last event ends
  std::size_t root_end_ = 0;  // where the root value ends (0: not yet)
  Last last_ = Last::Open;
  std::string key_;                           // the member name of the next value
  std::vector<Json*> stack_;                  // the open arrays and objects, innermost last
  std::vector<std::set<std::string>> names_;  // the member names of each open one
  Json root_;
};

constexpr long long kMaxSize = 1LL << 53;  // integers a JSON double holds exactly
/// Elements of an accessor without a bufferView (all zeros but for its sparse substitutions):
/// a few bytes of JSON must not make gigabytes of vertices.
constexpr long long kMaxZeroElements = 1LL << 24;
/// Vertices the scene's node instances may hold in all, when nodes repeat a mesh.
constexpr std::size_t kMaxInstancedVertices = std::size_t{1} << 25;

/// A face as assimp 5.2's glTF 2.0 reader makes it of a primitive: 1 (points), 2 (lines) or 3
/// corners.
struct Face {
  int corners = 0;
  std::array<std::uint32_t, 3> v{};
};

/// What a glTF 2.0 triangle mesh needs of the document, checked, and the mesh read from it.
class GltfReader {
 public:
  GltfReader(const Source& src, const Json& root, const std::filesystem::path& path,
             std::optional<std::string_view> glb_bin)
      : src_(src), root_(root), path_(path), glb_bin_(glb_bin) {}

  MeshSoup read() {
    if (root_.kind != Json::Kind::Object)
      src_.fail(root_.offset, "a glTF file holds one JSON object");
    const Json& asset = member(root_, "asset", "the file");
    if (asset.kind != Json::Kind::Object) src_.fail(asset.offset, "\"asset\" is not an object");
    const Json& version = member(asset, "version", "\"asset\"");
    if (version.kind != Json::Kind::String)
      src_.fail(version.offset, "\"asset.version\" is not a string such as \"2.0\"");
    if (version.text.rfind("1", 0) == 0) {
      src_.fail(version.offset, "glTF 1.0 is not read (version \"" + version.text + "\")",
                "re-export the file as glTF 2.0");
    }
    if (version.text.rfind("2.", 0) != 0) {
      src_.fail(version.offset, "glTF version \"" + version.text + "\" is not supported",
                "re-export the file as glTF 2.0");
    }
    check_required_extensions();
    for (const char* name : {"buffers", "bufferViews", "accessors", "meshes", "nodes", "scenes"})
      arrays_.emplace_back(name, &checked_array(name));
    check_buffers();
    check_buffer_views();
    check_meshes();
    check_nodes_and_scenes();
    return soup();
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

  /// A top-level array of objects (empty when absent), checked once in read().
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

  // ---- extensions ---------------------------------------------------------------------

  /// Whether ignoring extension `name` leaves the triangles of the scene as they are: the
  /// Khronos extensions of materials, textures, lights and metadata, which carry appearance
  /// only. Every other one (EXT_mesh_gpu_instancing, KHR_draco_mesh_compression,
  /// EXT_meshopt_compression, KHR_mesh_quantization, ...) changes or encodes the geometry, and
  /// this reader implements none of them.
  static bool is_appearance_only(std::string_view name) {
    static constexpr std::string_view kPrefixes[] = {"KHR_materials_"};
    static constexpr std::string_view kNames[] = {"KHR_texture_transform", "KHR_texture_basisu",
                                                  "EXT_texture_webp",      "EXT_texture_avif",
                                                  "KHR_lights_punctual",   "KHR_xmp_json_ld"};
    for (const std::string_view p : kPrefixes)
      if (name.substr(0, p.size()) == p) return true;
    for (const std::string_view n : kNames)
      if (name == n) return true;
    return false;
  }

  /// "extensionsRequired": a file that cannot be read without an extension this reader does
  /// not implement is refused, naming the extension, instead of read as something else (2
  /// instances of EXT_mesh_gpu_instancing read as one mesh, a Draco mesh as its fallback).
  void check_required_extensions() const {
    const Json* required = root_.find("extensionsRequired");
    if (required == nullptr) return;
    if (required->kind != Json::Kind::Array)
      src_.fail(required->offset, "\"extensionsRequired\" is not an array of names");
    for (std::size_t i = 0; i < required->items.size(); ++i) {
      const Json& name = required->items[i];
      if (name.kind != Json::Kind::String)
        src_.fail(name.offset, "extensionsRequired[" + std::to_string(i) + "] is not a name");
      if (is_appearance_only(name.text)) continue;
      const bool compression = name.text == "KHR_draco_mesh_compression" ||
                               name.text == "EXT_meshopt_compression" ||
                               name.text == "KHR_meshopt_compression";
      src_.fail(name.offset,
                "the file requires the extension '" + name.text +
                    "', which this reader does not implement (it reads core glTF 2.0 geometry)",
                compression ? "re-export the mesh without mesh compression"
                            : "re-export the mesh without that extension (apply it, or leave "
                              "it out)");
    }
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

  /// What a path that is not a regular file is, from its status: "which does not exist",
  /// "which is a folder", "which is a FIFO, not a regular file", ...
  static std::string not_a_file(const std::filesystem::file_status& st, const std::error_code& ec) {
    namespace fs = std::filesystem;
    if (ec && ec != std::errc::no_such_file_or_directory)
      return "which cannot be reached (" + ec.message() + ")";
    switch (st.type()) {
      case fs::file_type::not_found:
      case fs::file_type::none:
        return "which does not exist";
      case fs::file_type::directory:
        return "which is a folder, not a file";
      case fs::file_type::fifo:
        return "which is a FIFO, not a regular file";
      case fs::file_type::character:
        return "which is a character device, not a regular file";
      case fs::file_type::block:
        return "which is a block device, not a regular file";
      case fs::file_type::socket:
        return "which is a socket, not a regular file";
      default:
        return "which is not a regular file";
    }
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
        // The two media types glTF 2.0 gives buffers (assimp read any other as raw bytes).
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
        const std::string file = percent_decoded(uri->text);
        // A file name ends at a NUL: "cube.bin\u0000x" (or %00) read cube.bin.
        if (file.find('\0') != std::string::npos) {
          src_.fail(uri->offset,
                    name +
                        ".uri holds a NUL character (\\u0000 or %00), which no file "
                        "name can",
                    "name the .bin file beside the .gltf");
        }
        buffer.file = path_.parent_path() / file;
        std::error_code ec;
        const std::filesystem::file_status st = std::filesystem::status(buffer.file, ec);
        if (!std::filesystem::is_regular_file(st)) {
          src_.fail(uri->offset,
                    name + ".uri names '" + buffer.file.string() + "', " + not_a_file(st, ec),
                    std::filesystem::exists(st)
                        ? "copy the data into a regular .bin file beside the .gltf"
                        : "keep the .bin file beside the .gltf");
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

  // ---- accessors ----------------------------------------------------------------------

  /// Elements substituted into an accessor's data (glTF "sparse"), both lists tightly packed.
  struct Sparse {
    long long count = 0;
    std::size_t indices_view = 0, values_view = 0;
    long long indices_offset = 0, values_offset = 0;
    int index_size = 0;  // bytes of one index: 1, 2 or 4
    std::size_t at = 0;  // where "indices" starts in the text
  };

  struct Accessor {
    std::string name;  // "accessors[i]"
    long long count = 0;
    int component_type = 0;
    int element = 0;                  // bytes of one element, tightly packed
    std::optional<std::size_t> view;  // none: all zeros (but for the sparse substitutions)
    long long offset = 0, stride = 0;
    std::optional<Sparse> sparse;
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
    out.name = name;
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
    out.element = components(t.text) * component_size(out.component_type);
    const Json& count = member(a, "count", name);
    out.count = integer(count, name + ".count", 1, kMaxSize);
    out.offset = optional_integer(a, "byteOffset", name, 0, 0, kMaxSize);
    const Json* sparse = a.find("sparse");
    const Json* v = a.find("bufferView");
    if (v == nullptr && sparse == nullptr) {
      src_.fail(a.offset, name + " (" + what + ") has no \"bufferView\"",
                "give it one (without, every element is zero)");
    }
    if (v != nullptr) {
      out.view = index(*v, name + ".bufferView", "bufferViews");
      const View& view = views_[*out.view];
      out.stride = view.stride != 0 ? view.stride : out.element;
      // Elements that overlap: a stride of 8 for 12-byte positions read each vertex from the
      // bytes of two, a mesh that was then called "not manifold".
      if (out.stride < out.element) {
        src_.fail(v->offset, name + " has elements of " + std::to_string(out.element) +
                                 " bytes in bufferViews[" + std::to_string(*out.view) +
                                 "], whose byteStride " + std::to_string(out.stride) +
                                 " is smaller: glTF needs a stride of at least the element size");
      }
      const long long end = out.offset + out.stride * (out.count - 1) + out.element;
      if (end > view.length) {
        src_.fail(count.offset, name + " needs " + std::to_string(end) + " bytes of bufferViews[" +
                                    std::to_string(*out.view) + "], which has " +
                                    std::to_string(view.length));
      }
    } else if (out.count > kMaxZeroElements) {
      src_.fail(count.offset,
                name + " has no \"bufferView\" and a count of " + std::to_string(out.count) +
                    ", more than the " + std::to_string(kMaxZeroElements) +
                    " elements workspan makes of "
                    "zeros",
                "give it a bufferView");
    }
    if (sparse != nullptr) out.sparse = sparse_of(*sparse, out);
    return out;
  }

  /// The "sparse" member of accessor `a`.
  Sparse sparse_of(const Json& s, const Accessor& a) const {
    const std::string name = a.name + ".sparse";
    if (s.kind != Json::Kind::Object) src_.fail(s.offset, name + " is not an object");
    Sparse out;
    out.count = integer(member(s, "count", name), name + ".count", 1, a.count);
    // One of the two lists: its buffer view and offset, and the bytes they must hold.
    const auto part = [&](const char* key, std::size_t& view, long long& offset,
                          const std::function<long long(const Json&)>& element) {
      const Json& p = member(s, key, name);
      const std::string what = name + "." + key;
      if (p.kind != Json::Kind::Object) src_.fail(p.offset, what + " is not an object");
      view = index(member(p, "bufferView", what), what + ".bufferView", "bufferViews");
      offset = optional_integer(p, "byteOffset", what, 0, 0, kMaxSize);
      const long long end = offset + out.count * element(p);
      if (end > views_[view].length) {
        src_.fail(p.offset, what + " needs " + std::to_string(end) + " bytes of bufferViews[" +
                                std::to_string(view) + "], which has " +
                                std::to_string(views_[view].length));
      }
      return p.offset;
    };
    out.at = part("indices", out.indices_view, out.indices_offset, [&](const Json& p) {
      const Json& ct = member(p, "componentType", name + ".indices");
      const long long type = integer(ct, name + ".indices.componentType", 5120, 5126);
      if (type != 5121 && type != 5123 && type != 5125) {
        src_.fail(ct.offset, name + ".indices.componentType " + std::to_string(type) +
                                 " is not an unsigned byte, short or int (5121, 5123, 5125)");
      }
      out.index_size = component_size(type);
      return static_cast<long long>(out.index_size);
    });
    part("values", out.values_view, out.values_offset,
         [&](const Json&) { return static_cast<long long>(a.element); });
    return out;
  }

  static std::uint32_t little_endian(const unsigned char* bytes, int size) {
    std::uint32_t value = 0;
    for (int b = size - 1; b >= 0; --b) value = (value << 8) | bytes[b];
    return value;
  }

  /// The elements of `a`, tightly packed: the bytes of its buffer view (one element every
  /// stride bytes), or zeros, with the sparse substitutions made.
  std::vector<unsigned char> elements(const Accessor& a) {
    const auto size = static_cast<std::size_t>(a.element);
    std::vector<unsigned char> out(static_cast<std::size_t>(a.count) * size, 0);
    if (a.view) {
      const View& view = views_[*a.view];
      const std::string_view bytes = buffer_bytes(view.buffer);
      for (long long k = 0; k < a.count; ++k) {
        std::memcpy(out.data() + static_cast<std::size_t>(k) * size,
                    bytes.data() + view.offset + a.offset + k * a.stride, size);
      }
    }
    if (a.sparse) {
      const Sparse& s = *a.sparse;
      const View& iv = views_[s.indices_view];
      const View& vv = views_[s.values_view];
      const auto* indices = reinterpret_cast<const unsigned char*>(buffer_bytes(iv.buffer).data()) +
                            iv.offset + s.indices_offset;
      const auto* values = reinterpret_cast<const unsigned char*>(buffer_bytes(vv.buffer).data()) +
                           vv.offset + s.values_offset;
      for (long long k = 0; k < s.count; ++k) {
        const std::uint32_t i = little_endian(indices + k * s.index_size, s.index_size);
        if (i >= static_cast<std::uint64_t>(a.count)) {
          src_.fail(s.at, a.name + ".sparse.indices: index " + std::to_string(k) + " is " +
                              std::to_string(i) + ", past the " + std::to_string(a.count) +
                              " elements of " + a.name);
        }
        std::memcpy(out.data() + i * size, values + static_cast<std::size_t>(k) * size, size);
      }
    }
    return out;
  }

  // ---- meshes ---------------------------------------------------------------------------

  /// A mesh primitive as the checks accepted it; its vertices are decoded when a node uses it.
  struct Primitive {
    Accessor position;
    long long mode = 4;
    std::vector<Face> faces;
    std::optional<std::size_t> material;         // index into "materials"
    unsigned format = 1;                         // assimp's vertex format, see vertex_format
    std::vector<std::array<float, 3>> vertices;  // POSITION, decoded on first use
    std::vector<std::uint32_t> used;             // the vertices the faces use, in index order
  };

  /// The "count" of the accessor attribute `key` refers to (and its componentType), -1 when
  /// either is not there: for the vertex format, which looks leniently at attributes the checks
  /// do not need.
  long long attribute_count(const Json& attributes, const std::string& key,
                            int* component_type = nullptr) const {
    const Json* ref = attributes.find(key);
    const Json& accessors = top_level("accessors");
    if (ref == nullptr || ref->kind != Json::Kind::Number || ref->number < 0 ||
        ref->number != std::floor(ref->number) ||
        ref->number >= static_cast<double>(accessors.items.size()))
      return -1;
    const Json& a = accessors.items[static_cast<std::size_t>(ref->number)];
    if (component_type != nullptr) {
      const Json* ct = a.find("componentType");
      *component_type = ct != nullptr && ct->kind == Json::Kind::Number
                            ? static_cast<int>(std::clamp(ct->number, -1.0, 1e9))
                            : 0;
    }
    const Json* count = a.find("count");
    if (count == nullptr || count->kind != Json::Kind::Number ||
        count->number != std::floor(count->number))
      return -1;
    return static_cast<long long>(std::clamp(count->number, -1.0, 9e15));
  }

  /// The vertex format assimp 5.2's aiProcess_PreTransformVertices groups meshes by (its
  /// GetMeshVFormatUnique), from the attributes its glTF reader keeps: normals and tangents,
  /// texture coordinate and colour sets, each only with one element per vertex. (It also marks
  /// 3-component texture coordinates, which glTF 2.0 does not have.)
  unsigned vertex_format(const Json& attributes, long long vertices) const {
    unsigned format = 1;
    if (attribute_count(attributes, "NORMAL") == vertices) {
      format |= 0x2;
      if (attribute_count(attributes, "TANGENT") == vertices) format |= 0x4;
    }
    for (int t = 0; t < 8; ++t) {
      if (attribute_count(attributes, "TEXCOORD_" + std::to_string(t)) != vertices) break;
      format |= 0x100u << t;
    }
    for (int c = 0; c < 8; ++c) {
      int type = 0;
      if (attribute_count(attributes, "COLOR_" + std::to_string(c), &type) != vertices ||
          (type != 5126 && type != 5121 && type != 5123))
        break;
      format |= 0x1000000u << c;
    }
    return format;
  }

  /// The faces assimp 5.2's glTF 2.0 reader makes of `n` indices in `mode` (glTF's 0 to 6).
  static std::vector<Face> faces_of(long long mode, const std::vector<std::uint32_t>& index) {
    const std::size_t n = index.size();
    std::vector<Face> out;
    const auto add = [&](std::initializer_list<std::size_t> corners) {
      Face f;
      for (const std::size_t c : corners) f.v[static_cast<std::size_t>(f.corners++)] = index[c];
      out.push_back(f);
    };
    switch (mode) {
      case 0:  // points
        for (std::size_t i = 0; i < n; ++i) add({i});
        break;
      case 1:  // lines (an odd last index is dropped)
        for (std::size_t i = 0; i + 1 < n; i += 2) add({i, i + 1});
        break;
      case 2:  // line loop
      case 3:  // line strip
        for (std::size_t i = 1; i < n; ++i) add({i - 1, i});
        if (mode == 2) add({n - 1, 0});
        break;
      case 4:  // triangles
        for (std::size_t i = 0; i + 2 < n; i += 3) add({i, i + 1, i + 2});
        break;
      case 5:  // triangle strip: every other triangle turned, so that all face the same way
        for (std::size_t i = 0; i + 2 < n; ++i) {
          if (i % 2 == 1) {
            add({i + 1, i, i + 2});
          } else {
            add({i, i + 1, i + 2});
          }
        }
        break;
      default:  // 6, triangle fan
        for (std::size_t i = 1; i + 1 < n; ++i) add({0, i, i + 1});
        break;
    }
    return out;
  }

  void check_meshes() {
    const Json& meshes = top_level("meshes");
    meshes_.resize(meshes.items.size());
    morphed_.assign(meshes.items.size(), false);
    for (std::size_t m = 0; m < meshes.items.size(); ++m) {
      const std::string mesh_name = at("meshes", m);
      const Json& primitives = member(meshes.items[m], "primitives", mesh_name);
      if (primitives.kind != Json::Kind::Array || primitives.items.empty())
        src_.fail(primitives.offset, mesh_name + ".primitives is not a non-empty array");
      for (std::size_t p = 0; p < primitives.items.size(); ++p) {
        const Json& prim = primitives.items[p];
        const std::string name = mesh_name + ".primitives[" + std::to_string(p) + "]";
        if (prim.kind != Json::Kind::Object) src_.fail(prim.offset, name + " is not an object");
        if (const Json* targets = prim.find("targets");
            targets != nullptr && !(targets->kind == Json::Kind::Array && targets->items.empty()))
          morphed_[m] = true;
        const Json& attributes = member(prim, "attributes", name);
        if (attributes.kind != Json::Kind::Object)
          src_.fail(attributes.offset, name + ".attributes is not an object");
        const Json& position_ref = member(attributes, "POSITION", name + ".attributes");
        Primitive out;
        out.position = accessor(position_ref, name + ".attributes.POSITION", "VEC3", {5126},
                                "VEC3 of floats (5126)");
        const long long mode = optional_integer(prim, "mode", name, 4, 0, 6);
        out.mode = mode;
        // assimp made count - 1 segments of a line strip or loop and count - 2 triangles of a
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
        std::vector<std::uint32_t> index;
        if (const Json* ref = prim.find("indices")) {
          const std::string what = name + ".indices";
          const Accessor indices = accessor(*ref, what, "SCALAR", {5121, 5123, 5125},
                                            "SCALAR unsigned bytes, shorts or ints");
          if (mode == 4 && indices.count % 3 != 0) {
            src_.fail(ref->offset, what + " holds " + std::to_string(indices.count) +
                                       " indices, not a multiple of 3 for triangles");
          }
          check_count(indices.count, *ref, what);
          // Every index below the vertex count: assimp dropped the faces of the others.
          const std::vector<unsigned char> bytes = elements(indices);
          index.resize(static_cast<std::size_t>(indices.count));
          for (std::size_t k = 0; k < index.size(); ++k) {
            index[k] = little_endian(bytes.data() + k * static_cast<std::size_t>(indices.element),
                                     indices.element);
            if (index[k] >= static_cast<std::uint64_t>(out.position.count)) {
              src_.fail(ref->offset, what + ": index " + std::to_string(k) + " is " +
                                         std::to_string(index[k]) + ", past the " +
                                         std::to_string(out.position.count) +
                                         " vertices of its POSITION");
            }
          }
        } else {
          check_count(out.position.count, position_ref, name + ".attributes.POSITION");
          if (mode == 4 && out.position.count % 3 != 0) {
            src_.fail(position_ref.offset, name + " has no indices and " +
                                               std::to_string(out.position.count) +
                                               " vertices, not a multiple of 3 for triangles");
          }
          index.resize(static_cast<std::size_t>(out.position.count));
          for (std::size_t k = 0; k < index.size(); ++k) index[k] = static_cast<std::uint32_t>(k);
        }
        out.faces = faces_of(mode, index);
        if (const Json* material = prim.find("material"))
          out.material = material_index(*material, name + ".material");
        out.format = vertex_format(attributes, out.position.count);
        meshes_[m].push_back(std::move(out));
      }
    }
  }

  std::size_t material_index(const Json& ref, const std::string& what) const {
    const Json* materials = root_.find("materials");
    const std::size_t n =
        materials != nullptr && materials->kind == Json::Kind::Array ? materials->items.size() : 0;
    if (n == 0) src_.fail(ref.offset, what + " refers to materials, but the file has none");
    const auto i = static_cast<std::size_t>(
        integer(ref, what + " (an index into materials)", 0, static_cast<long long>(n) - 1));
    if (materials->items[i].kind != Json::Kind::Object)
      src_.fail(materials->items[i].offset, at("materials", i) + " is not an object");
    return i;
  }

  /// The vertices of primitive `p` and the ones its faces use, decoded once.
  Primitive& decoded(Primitive& p) {
    if (!p.vertices.empty()) return p;
    const std::vector<unsigned char> bytes = elements(p.position);
    p.vertices.resize(static_cast<std::size_t>(p.position.count));
    for (std::size_t k = 0; k < p.vertices.size(); ++k) {
      for (std::size_t c = 0; c < 3; ++c)
        p.vertices[k][c] = std::bit_cast<float>(little_endian(bytes.data() + 12 * k + 4 * c, 4));
    }
    std::vector<char> used(p.vertices.size(), 0);
    for (const Face& f : p.faces) {
      for (int c = 0; c < f.corners; ++c) used[f.v[static_cast<std::size_t>(c)]] = 1;
    }
    for (std::size_t k = 0; k < used.size(); ++k) {
      if (used[k]) p.used.push_back(static_cast<std::uint32_t>(k));
    }
    return p;
  }

  // ---- nodes and scenes ----------------------------------------------------------------

  struct Node {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    bool identity = true;  // `local` is exactly the identity
    std::optional<std::size_t> mesh;
    std::vector<std::size_t> children;
  };

  /// Node member `key`, an array of `n` numbers, or nothing when the node has none.
  std::optional<std::vector<double>> numbers(const Json& node, const char* key, std::size_t n,
                                             const std::string& name) const {
    const Json* v = node.find(key);
    if (v == nullptr) return std::nullopt;
    bool ok = v->kind == Json::Kind::Array && v->items.size() == n;
    for (std::size_t i = 0; ok && i < n; ++i) ok = v->items[i].kind == Json::Kind::Number;
    if (!ok)
      src_.fail(v->offset,
                name + "." + key + " is not an array of " + std::to_string(n) + " numbers");
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = v->items[i].number;
    return out;
  }

  /// The node's transform: its "matrix" (column-major), or translation * rotation * scale.
  void read_transform(const Json& json, const std::string& name, Node& node) const {
    const auto matrix = numbers(json, "matrix", 16, name);
    const auto translation = numbers(json, "translation", 3, name);
    const auto rotation = numbers(json, "rotation", 4, name);
    const auto scale = numbers(json, "scale", 3, name);
    if (matrix) {
      for (const char* key : {"translation", "rotation", "scale"}) {
        if (const Json* v = json.find(key)) {
          src_.fail(v->offset, name + " has both \"matrix\" and \"" + key + "\"",
                    "give one or the other, as glTF 2.0 says");
        }
      }
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r)
          node.local(r, c) = (*matrix)[static_cast<std::size_t>(4 * c + r)];
      }
      // The last row is not applied (vertices are transformed as points, w = 1): glTF's node
      // matrices are affine, and one with another last row (a projection) was read as if it
      // were (0, 0, 0, 1).
      if (node.local.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
        src_.fail(json.find("matrix")->offset,
                  name + ".matrix has the last row (" + format_g(node.local(3, 0)) + ", " +
                      format_g(node.local(3, 1)) + ", " + format_g(node.local(3, 2)) + ", " +
                      format_g(node.local(3, 3)) +
                      "), not (0, 0, 0, 1): glTF node matrices are affine (elements 4, 8, 12 "
                      "of the 16 are 0 and element 16 is 1)");
      }
    } else {
      // The rotation matrix of the quaternion (x, y, z, w) as assimp and the glTF
      // specification write it, times the scale of each column, then the translation.
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      if (rotation) {
        const double x = (*rotation)[0], y = (*rotation)[1], z = (*rotation)[2], w = (*rotation)[3];
        // The formula rotates only by a unit quaternion (as glTF 2.0 requires); of another
        // length it shears and scales: (0.5, 0, 0, 0.5) squashed a cube to half its depth, and
        // (0, 0, 0, 0) was the identity. Exporters write floats, within 1e-7 of length 1.
        const double length = std::sqrt(x * x + y * y + z * z + w * w);
        if (!(std::abs(length - 1.0) <= 1e-3)) {
          src_.fail(json.find("rotation")->offset,
                    name + ".rotation (x, y, z, w) has length " + format_g(length) +
                        ", not 1: glTF rotations are unit quaternions",
                    "divide it by its length, or re-export the mesh");
        }
        r << 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),  //
            2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),   //
            2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y);
      }
      for (int c = 0; c < 3; ++c) {
        const double s = scale ? (*scale)[static_cast<std::size_t>(c)] : 1.0;
        for (int row = 0; row < 3; ++row) node.local(row, c) = r(row, c) * s;
      }
      for (int row = 0; row < 3; ++row)
        node.local(row, 3) = translation ? (*translation)[static_cast<std::size_t>(row)] : 0.0;
    }
    node.identity = node.local == Eigen::Matrix4d::Identity();
  }

  /// Refuse a node that places mesh `m` with morph targets at weights other than 0: the
  /// reader does not add the targets' displacements (a cube with one target of its own
  /// positions at weight 1, twice its size, was read as the cube, exit 0).
  void check_morph_weights(const Json& node, const std::string& name, std::size_t m) const {
    if (!morphed_[m]) return;
    const Json* weights = node.find("weights");  // the node's, else the mesh's (glTF 2.0)
    if (weights == nullptr) weights = top_level("meshes").items[m].find("weights");
    if (weights == nullptr) return;  // every weight 0
    bool zero = weights->kind == Json::Kind::Array;
    for (std::size_t i = 0; zero && i < weights->items.size(); ++i)
      zero = weights->items[i].kind == Json::Kind::Number && weights->items[i].number == 0.0;
    if (!zero) {
      src_.fail(weights->offset,
                name + " places meshes[" + std::to_string(m) +
                    "] with morph target weights other than 0, which this reader does not apply",
                "apply the morph targets (shape keys) to the mesh before exporting it");
    }
  }

  void check_nodes_and_scenes() {
    const Json& nodes = top_level("nodes");
    nodes_.resize(nodes.items.size());
    std::vector<long long> parent(nodes.items.size(), -1);
    for (std::size_t n = 0; n < nodes.items.size(); ++n) {
      const Json& node = nodes.items[n];
      const std::string name = at("nodes", n);
      if (const Json* mesh = node.find("mesh")) {
        nodes_[n].mesh = index(*mesh, name + ".mesh", "meshes");
        check_morph_weights(node, name, *nodes_[n].mesh);
      }
      read_transform(node, name, nodes_[n]);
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
        nodes_[n].children.push_back(child);
      }
    }
    // One parent each: a node that no walk down from the nodes without a parent reaches has a
    // chain of parents that never ends, a cycle.
    std::vector<char> reached(nodes.items.size(), 0);
    std::vector<std::size_t> todo;
    for (std::size_t n = 0; n < nodes.items.size(); ++n) {
      if (parent[n] < 0) todo.push_back(n);
    }
    while (!todo.empty()) {
      const std::size_t n = todo.back();
      todo.pop_back();
      reached[n] = 1;
      for (const std::size_t c : nodes_[n].children) todo.push_back(c);
    }
    for (std::size_t n = 0; n < nodes.items.size(); ++n) {
      if (!reached[n])
        src_.fail(nodes.items[n].offset,
                  at("nodes", n) + " is its own ancestor; glTF nodes form trees");
    }
    const Json& scenes = top_level("scenes");
    for (std::size_t s = 0; s < scenes.items.size(); ++s) {
      const Json* list = scenes.items[s].find("nodes");
      if (list == nullptr) continue;
      if (list->kind != Json::Kind::Array)
        src_.fail(list->offset, at("scenes", s) + ".nodes is not an array");
      for (const Json& n : list->items) index(n, at("scenes", s) + ".nodes", "nodes");
    }
    std::size_t scene = 0;
    if (const Json* ref = root_.find("scene")) {
      scene = index(*ref, "\"scene\"", "scenes");
    } else if (scenes.items.empty()) {
      const Json* list = root_.find("scenes");
      src_.fail(list != nullptr ? list->offset : root_.offset,
                "the file has no scene, so no node places its meshes",
                "add \"scenes\": [{\"nodes\": [...]}] naming the nodes, or re-export the file");
    }
    if (const Json* list = scenes.items[scene].find("nodes")) {
      for (const Json& n : list->items) scene_nodes_.push_back(static_cast<std::size_t>(n.number));
    }
  }

  // ---- the mesh --------------------------------------------------------------------------

  /// The rank of each material in the order assimp's reader first meets it, which is the
  /// order of the meshes it makes: it reads the scene's nodes in turn, each node's children
  /// before the node's own mesh, and each node and mesh once.
  std::vector<std::size_t> material_ranks() const {
    const Json* materials = root_.find("materials");
    std::vector<std::size_t> rank(materials != nullptr ? materials->items.size() : 0,
                                  kDefaultMaterial);
    std::size_t next = 0;
    std::vector<char> node_read(nodes_.size(), 0), mesh_read(meshes_.size(), 0);
    std::vector<std::pair<std::size_t, std::size_t>> stack;  // node, its next child
    for (const std::size_t root : scene_nodes_) {
      if (node_read[root]) continue;
      node_read[root] = 1;
      stack.emplace_back(root, 0);
      while (!stack.empty()) {
        const std::size_t n = stack.back().first;
        const std::size_t c = stack.back().second++;
        if (c < nodes_[n].children.size()) {
          const std::size_t child = nodes_[n].children[c];
          if (!node_read[child]) {
            node_read[child] = 1;
            stack.emplace_back(child, 0);
          }
          continue;
        }
        stack.pop_back();
        const std::optional<std::size_t> m = nodes_[n].mesh;
        if (!m || mesh_read[*m]) continue;
        mesh_read[*m] = 1;
        for (const Primitive& p : meshes_[*m]) {
          if (p.material && rank[*p.material] == kDefaultMaterial) rank[*p.material] = next++;
        }
      }
    }
    return rank;
  }

  /// The scene's triangles in world coordinates, each primitive contributing the vertices its
  /// faces use, in the order assimp 5.2 listed them (io/gltf.h).
  MeshSoup soup() {
    // The node instances, a node before its children (a node the scene lists twice, or lists
    // beside its parent, is there twice, as in assimp's node tree), with world transforms.
    struct Instance {
      Eigen::Matrix4d world;
      bool identity = true;
      std::size_t mesh = 0;
    };
    std::vector<Instance> instances;
    struct Pending {
      Eigen::Matrix4d parent;  // the parent's world transform
      bool identity = true;
      std::size_t node = 0;
    };
    std::vector<Pending> stack;
    for (auto n = scene_nodes_.rbegin(); n != scene_nodes_.rend(); ++n)
      stack.push_back({Eigen::Matrix4d::Identity(), true, *n});
    while (!stack.empty()) {
      const Pending at = stack.back();
      stack.pop_back();
      const Node& node = nodes_[at.node];
      Instance world{at.parent, at.identity, 0};
      if (!node.identity) {
        world.world = at.identity ? node.local : Eigen::Matrix4d(at.parent * node.local);
        world.identity = false;
      }
      for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
        stack.push_back({world.world, world.identity, *c});
      if (node.mesh) {
        world.mesh = *node.mesh;
        instances.push_back(world);
      }
    }
    // Grouped as assimp's aiProcess_PreTransformVertices merged them: by material (the
    // primitives without one last), then by vertex format; instances in order within a group.
    const std::vector<std::size_t> rank = material_ranks();
    struct Use {
      std::size_t material, instance, primitive;
      unsigned format;
    };
    std::vector<Use> uses;
    std::size_t vertices = 0, distinct = 0;  // placed, and in the meshes placed
    std::vector<char> placed(meshes_.size(), 0);
    for (std::size_t i = 0; i < instances.size(); ++i) {
      const std::vector<Primitive>& primitives = meshes_[instances[i].mesh];
      for (std::size_t p = 0; p < primitives.size(); ++p) {
        const Primitive& prim = primitives[p];
        uses.push_back(
            {prim.material ? rank[*prim.material] : kDefaultMaterial, i, p, prim.format});
        vertices += static_cast<std::size_t>(prim.position.count);
        if (!placed[instances[i].mesh]) distinct += static_cast<std::size_t>(prim.position.count);
      }
      placed[instances[i].mesh] = 1;
    }
    if (vertices > distinct && vertices > kMaxInstancedVertices) {
      src_.fail(root_.offset,
                "the scene's nodes place " + std::to_string(vertices) +
                    " vertices, more than the " + std::to_string(kMaxInstancedVertices) +
                    " workspan reads",
                "use each mesh from fewer nodes");
    }
    std::stable_sort(uses.begin(), uses.end(), [](const Use& a, const Use& b) {
      return a.material != b.material ? a.material < b.material : a.format < b.format;
    });
    MeshSoup out;
    std::vector<std::uint32_t> slot;
    for (const Use& use : uses) {
      const Instance& instance = instances[use.instance];
      Primitive& p = decoded(meshes_[instance.mesh][use.primitive]);
      slot.assign(p.vertices.size(), 0);
      const Eigen::Matrix3d linear = instance.world.topLeftCorner<3, 3>();
      const Eigen::Vector3d shift = instance.world.topRightCorner<3, 1>();
      for (const std::uint32_t v : p.used) {
        slot[v] = static_cast<std::uint32_t>(out.points.size());
        const Eigen::Vector3d x(p.vertices[v][0], p.vertices[v][1], p.vertices[v][2]);
        if (instance.identity) {
          out.points.push_back({x[0], x[1], x[2]});  // bit for bit, -0 included
        } else {
          const Eigen::Vector3d y = linear * x + shift;
          out.points.push_back({y[0], y[1], y[2]});
        }
      }
      // A mirroring transform turns the faces inside out; the specification turns them back
      // (assimp did not).
      const bool mirrored = !instance.identity && linear.determinant() < 0;
      for (const Face& f : p.faces) {
        if (f.corners < 3) continue;  // points and lines are not part of a surface
        if (mirrored) {
          out.polygons.push_back({slot[f.v[0]], slot[f.v[2]], slot[f.v[1]]});
        } else {
          out.polygons.push_back({slot[f.v[0]], slot[f.v[1]], slot[f.v[2]]});
        }
      }
    }
    return out;
  }

  static constexpr std::size_t kDefaultMaterial = static_cast<std::size_t>(-1);

  const Source& src_;
  const Json& root_;
  const std::filesystem::path& path_;
  std::optional<std::string_view> glb_bin_;
  std::vector<std::pair<std::string_view, const Json*>> arrays_;  // the checked top-level arrays
  std::vector<Buffer> buffers_;
  std::vector<View> views_;
  std::vector<std::vector<Primitive>> meshes_;
  std::vector<bool> morphed_;  // meshes with a primitive with morph targets
  std::vector<Node> nodes_;
  std::vector<std::size_t> scene_nodes_;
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

MeshSoup read_gltf_soup(const std::filesystem::path& path) {
  const std::string file = read_input_file(path, "mesh file");
  const std::string_view all(file);
  std::string_view json = all;
  std::optional<std::string_view> bin;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".glb") {
    // The GLB container: a 12-byte header (magic, version, length), a JSON chunk, and an
    // optional BIN chunk, each chunk a length, a type and its bytes.
    if (all.size() < 12 || all.substr(0, 4) != "glTF")
      fail_byte(path, 0, "not a GLB file (it does not start with 'glTF'); re-export it as .glb");
    if (le32(all, 4) == 1)
      fail_byte(path, 4, "GLB version 1 (glTF 1.0) is not read; re-export the file as glTF 2.0");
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
  const Source source{path, json, ext == ".glb"};
  const Json root = JsonBuilder(source).document();
  return GltfReader(source, root, path, bin).read();
}

}  // namespace workspan
