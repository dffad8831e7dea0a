// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/mesh_check.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "common/csv.h"

namespace workspan {

using detail::fail_at;

namespace {

struct Token {
  std::string text;
  std::size_t column;  // 1-based
};

/// The blanks of assimp's text readers (IsSpaceOrNewLine): not '\v', which std::isspace
/// counts, so "\vvertex" was a keyword here and skipped by assimp (tests/fuzz/crashes/stl_ascii/).
bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\n';
}

/// Blank-separated tokens of one line, up to a comment character (0: none).
std::vector<Token> tokens(const std::string& line, char comment) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    if (i >= line.size() || (comment != 0 && line[i] == comment)) break;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    out.push_back({line.substr(start, i - start), start + 1});
  }
  return out;
}

/// Tokens across lines, each with its line and column: for the formats whose records may be
/// split over lines (OFF) or whose layout is a token grammar (ASCII STL).
class TokenReader {
 public:
  TokenReader(const std::filesystem::path& path, std::istream& in, char comment)
      : path_(path), in_(in), comment_(comment) {}

  /// The next token; false at the end of the file.
  bool next(Token& t) {
    while (pending_.empty()) {
      if (!std::getline(in_, text_)) return false;
      ++lines_read_;
      pending_ = tokens(text_, comment_);
      std::reverse(pending_.begin(), pending_.end());
    }
    t = pending_.back();
    pending_.pop_back();
    line_ = lines_read_;
    return true;
  }

  /// The next token, or an error naming what the file ends before.
  Token require(const std::string& ends_before) {
    Token t;
    if (!next(t)) fail_at(path_, lines_read_, 1, "the file ends before " + ends_before);
    return t;
  }

  /// The line of the token or line last returned (the last line read at the end of the file).
  std::size_t line() const { return line_; }

  /// Drop what is left of the current line (colours after OFF coordinates, an STL name).
  void skip_line() { pending_.clear(); }

  /// Whether the line of the token last returned has more tokens.
  bool more_on_line() const { return !pending_.empty(); }

  /// The tokens of the next line that has any (what is left of the current line is dropped);
  /// empty at the end of the file.
  std::vector<Token> next_line() {
    pending_.clear();
    std::vector<Token> out;
    comment_line_ = 0;
    while (out.empty() && std::getline(in_, text_)) {
      ++lines_read_;
      out = tokens(text_, comment_);
      if (out.empty() && comment_line_ == 0) {
        const std::size_t first = text_.find_first_not_of(" \t\r");
        if (first != std::string::npos && text_[first] == comment_) comment_line_ = lines_read_;
      }
    }
    line_ = lines_read_;
    return out;
  }

  const std::filesystem::path& path() const { return path_; }

  /// The first comment line next_line() passed over on its last call (0: none).
  std::size_t comment_line() const { return comment_line_; }

  [[noreturn]] void fail(const Token& t, const std::string& what,
                         const std::string& fix = detail::kMeshFix) const {
    fail_at(path_, line_, t.column, what, fix);
  }

 private:
  const std::filesystem::path& path_;
  std::istream& in_;
  char comment_;
  std::string text_;
  std::vector<Token> pending_;  // tokens of the current line still to read, last first
  std::size_t lines_read_ = 0;
  std::size_t line_ = 0;          // the line of the token last returned
  std::size_t comment_line_ = 0;  // see comment_line()
};

/// A whole number written as one: an optional sign and digits ("4." or "4e0" is not an index
/// to assimp's readers).
bool parse_index(const std::string& s, long long& out);

/// OFF's counts and indices as assimp's OFF reader takes them (strtoul10): digits only, no sign.
/// "+3" was a 3 here and a 0 there, which misaligned its faces and crashed it
/// (tests/fuzz/crashes/off/).
bool parse_off_count(const std::string& s, long long& out) {
  return !s.empty() && s[0] != '+' && s[0] != '-' && parse_index(s, out);
}

bool parse_index(const std::string& s, long long& out) {
  const char* begin = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
  const char* end = s.data() + s.size();
  if (begin != s.data() && begin != end && (*begin == '-' || *begin == '+')) return false;  // "+-1"
  const std::from_chars_result r = std::from_chars(begin, end, out);
  return begin != end && r.ec == std::errc() && r.ptr == end;
}

/// assimp's text readers stop a line (or the file) at a NUL byte, and end a line at a carriage
/// return or a form feed, so a text mesh holding one is read misaligned after the checks here
/// passed it: an OFF file aborted assimp's triangulation (NUL), another made its OFF reader read
/// out of bounds and an ASCII STL leaked in its STL reader (a '\r' inside a line;
/// tests/fuzz/crashes/). Refuse them, naming the line and column; a '\r' right before the line's
/// '\n' (CRLF) is fine. Rewinds `in`.
void check_no_nul(const std::filesystem::path& path, std::ifstream& in) {
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t at = line.find('\0');
    if (at != std::string::npos)
      fail_at(path, number, at + 1, "a NUL byte in a text mesh file (corrupt or binary data)");
    const std::size_t cr = line.find('\r');
    if (cr != std::string::npos && cr + 1 < line.size())
      fail_at(path, number, cr + 1,
              "a carriage return inside a line (mesh readers take it for a line break)",
              "end lines with \\n or \\r\\n, or re-export the mesh");
    // A form feed is a line end to assimp too (IsLineEnd), and no mesh writer puts one there.
    const std::size_t ff = line.find('\f');
    if (ff != std::string::npos)
      fail_at(path, number, ff + 1, "a form feed in a text mesh file (corrupt data?)");
  }
  in.clear();
  in.seekg(0);
}

/// assimp's OFF reader takes every line after the counts for a vertex or a face, comment lines
/// too: comments between them misaligned its faces and crashed it (tests/fuzz/crashes/off/).
void refuse_comment(const TokenReader& r) {
  if (r.comment_line() != 0)
    fail_at(r.path(), r.comment_line(), 1,
            "a comment line among the vertices and faces (mesh readers take it for data)",
            "remove it, or move comments before the counts");
}

/// OFF as assimp reads it: the header, then one vertex a line (colours may follow), then one
/// face a line (its vertex count, the indices, maybe a colour).
void check_off(const std::filesystem::path& path, std::ifstream& in, MeshSoup& out) {
  TokenReader r(path, in, '#');
  Token t;
  if (!r.next(t)) fail_at(path, 1, 1, "the file is empty");
  // The header as assimp reads it: [ST][C][N][4][n]OFF, one token (assimp also takes what
  // follows "OFF" in the same token as the counts: tests/fuzz/crashes/off/).
  const auto is_off_header = [](std::string_view h) {
    for (const std::string_view prefix : {"ST", "C", "N", "4", "n"})
      if (h.substr(0, prefix.size()) == prefix) h.remove_prefix(prefix.size());
    return h == "OFF";
  };
  if (!is_off_header(t.text))
    r.fail(t,
           "expected the 'OFF' header (OFF, COFF, NOFF, 4OFF, STOFF ...), found '" + t.text + "'");
  if (t.text.find('n') != std::string::npos)
    r.fail(t, "the nOFF variant (a dimension before the counts) is not supported",
           "write the mesh as plain OFF (three coordinates a vertex)");
  const bool homogeneous = t.text.find('4') != std::string::npos;
  // assimp reads the three counts from one line and the vertices from the next: counts split
  // over two lines were read misaligned there and crashed its OFF reader, and two counts alone
  // fail in it (tests/fuzz/crashes/off/).
  long long counts[3] = {0, 0, 0};  // vertices, faces, edges
  for (int k = 0; k < 3; ++k) {
    if (k > 0 && !r.more_on_line()) {
      r.fail(t, "the vertex, face and edge counts must be on one line",
             "write the counts as one line: vertices faces edges");
    }
    t = r.require("the vertex, face and edge counts");
    if (!parse_off_count(t.text, counts[k]) || counts[k] < 0)
      r.fail(t, "'" + t.text + "' is not a count", "write three whole numbers after OFF");
    if (k < 2 && counts[k] == 0)
      r.fail(t, std::string("the file declares no ") + (k == 0 ? "vertices" : "faces"));
  }
  std::vector<std::array<double, 3>> vertices;
  vertices.reserve(static_cast<std::size_t>(std::min<long long>(counts[0], 1 << 20)));
  for (long long v = 0; v < counts[0]; ++v) {
    const std::string vertex =
        "vertex " + std::to_string(v + 1) + " of " + std::to_string(counts[0]);
    const std::vector<Token> line = r.next_line();
    if (line.empty()) fail_at(path, r.line(), 1, "the file ends before " + vertex);
    refuse_comment(r);
    const std::size_t coordinates = homogeneous ? 4 : 3;
    if (line.size() < coordinates)
      r.fail(line.back(), vertex + " has fewer than " + (homogeneous ? "four" : "three") +
                              " coordinates on its line");
    double x[4] = {0, 0, 0, 1};
    for (std::size_t k = 0; k < coordinates; ++k) {
      if (!parse_finite_double(line[k].text, x[k]))
        r.fail(line[k],
               "'" + line[k].text + "' " + number_fault(line[k].text) + " (" + vertex + ")");
      if (k == 3 && x[k] == 0) r.fail(line[k], "the homogeneous coordinate of " + vertex + " is 0");
    }
    if (homogeneous) {
      for (int k = 0; k < 3; ++k) x[k] /= x[3];
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(x[k]))
          r.fail(line[3], vertex + " divided by its homogeneous coordinate is not finite");
    }
    vertices.push_back({x[0], x[1], x[2]});
  }
  for (long long f = 0; f < counts[1]; ++f) {
    const std::string face = "face " + std::to_string(f + 1) + " of " + std::to_string(counts[1]);
    const std::vector<Token> line = r.next_line();
    if (line.empty()) fail_at(path, r.line(), 1, "the file ends before " + face);
    refuse_comment(r);
    long long n = 0;
    if (!parse_off_count(line[0].text, n) || n < 3)
      r.fail(line[0],
             "'" + line[0].text + "' is not a face's vertex count (3 or more, digits only)");
    if (n > 9)  // assimp's OFF reader drops such a face and then miscounts the rest
      r.fail(line[0], face + " has " + line[0].text + " vertices; at most 9 are read",
             "triangulate the mesh before export");
    if (static_cast<long long>(line.size()) < 1 + n)
      r.fail(line.back(),
             face + " lists fewer than its " + std::to_string(n) + " vertices on its line");
    std::vector<std::size_t> polygon;
    for (long long k = 1; k <= n; ++k) {
      const Token& i = line[static_cast<std::size_t>(k)];
      long long index = 0;
      if (!parse_off_count(i.text, index) || index < 0 || index >= counts[0]) {
        r.fail(i, "face index '" + i.text + "' is not a vertex (0 to " +
                      std::to_string(counts[0] - 1) + ")");
      }
      // One point per corner, in the order the faces use them: a vertex no face uses is left
      // out (from_soup merges the corners that share a position).
      polygon.push_back(out.points.size());
      out.points.push_back(vertices[static_cast<std::size_t>(index)]);
    }
    out.polygons.push_back(std::move(polygon));
  }
  // What follows the last face (a second mesh, garbage, a face count too small) is not guessed
  // at; comment lines may follow.
  const std::vector<Token> rest = r.next_line();
  if (!rest.empty()) {
    r.fail(rest[0],
           "'" + rest[0].text + "' follows the last of the " + std::to_string(counts[1]) +
               " faces the header announces",
           "remove what follows the faces, or give the right face count after OFF");
  }
}

/// OBJ: `v x y z` lines (optionally a weight w, which divides, or a colour r g b, skipped), then
/// `f` lines of corners v, v/vt, v//vn or v/vt/vn, 1-based, a negative index counting back from
/// the latest defined; `vt` and `vn` are counted for the corners' checks; other lines are
/// skipped. The rules of the check that ran before assimp read OBJ files are kept, so that every
/// file read before reads the same: a line whose first word starts with f, p or l is a face,
/// points or a polyline to assimp ("fX 2 8 62" was a face to it, and an index out of range there
/// leaked inside assimp: found by fuzzing), so every such line's indices must exist; only faces
/// make the mesh.
void read_obj(const std::filesystem::path& path, std::ifstream& in, MeshSoup& out) {
  std::string line;
  std::size_t number = 0;
  std::vector<std::array<double, 3>> vertices;
  long long faces = 0, textures = 0, normals = 0;
  // An index of a face corner: 1-based, negative counts back from the latest one defined.
  const auto check_index = [&](const std::string& text, long long defined, const char* what,
                               std::size_t column) {
    long long index = 0;
    if (!parse_index(text, index) || index == 0 || index > defined || -index > defined) {
      fail_at(path, number, column,
              std::string(what) + " index '" + text + "' is not one of the " +
                  std::to_string(defined) + " " + what + "s defined so far");
    }
  };
  while (std::getline(in, line)) {
    ++number;
    const std::vector<Token> t = tokens(line, '#');
    if (t.empty()) continue;
    if (t[0].text == "vt") {
      ++textures;
    } else if (t[0].text == "vn") {
      ++normals;
    } else if (t[0].text == "v") {
      if (t.size() < 4) fail_at(path, number, t[0].column, "a vertex needs three coordinates");
      // x y z, x y z w or x y z r g b: assimp read those and dropped a vertex of any other
      // count of numbers (every index after it then named the next vertex).
      if (t.size() != 4 && t.size() != 5 && t.size() != 7)
        fail_at(path, number, t[4].column,
                "a vertex holds x y z, x y z w or x y z r g b; this one has " +
                    std::to_string(t.size() - 1) + " values");
      std::array<double, 3> x{};
      for (std::size_t k = 1; k < 4; ++k) {
        if (!parse_finite_double(t[k].text, x[k - 1]))
          fail_at(path, number, t[k].column, "'" + t[k].text + "' " + number_fault(t[k].text));
      }
      if (t.size() == 5) {  // homogeneous: divided by w, as assimp did
        double w = 0;
        if (!parse_finite_double(t[4].text, w) || w == 0)
          fail_at(path, number, t[4].column,
                  "'" + t[4].text + "' is not a weight w (a finite number, not 0)");
        for (double& c : x) {
          c /= w;
          if (!std::isfinite(c))
            fail_at(path, number, t[4].column, "the vertex divided by its weight w is not finite");
        }
      }
      vertices.push_back(x);
    } else if (const char kind = t[0].text[0]; kind == 'f' || kind == 'p' || kind == 'l') {
      const auto defined = static_cast<long long>(vertices.size());
      if (kind == 'f' && t.size() < 4)
        fail_at(path, number, t[0].column, "a face needs at least three vertices");
      std::vector<std::size_t> polygon;
      for (std::size_t k = 1; k < t.size(); ++k) {
        // v, v/vt, v//vn or v/vt/vn; OBJ counts from 1, negative indices count back.
        const std::string& corner = t[k].text;
        const std::size_t slash = corner.find('/');
        const std::string index_text = corner.substr(0, slash);
        long long index = 0;
        if (!parse_index(index_text, index) || index == 0 || index > defined || -index > defined) {
          fail_at(path, number, t[k].column,
                  (kind == 'f'   ? "face"
                   : kind == 'p' ? "point"
                                 : "line") +
                      std::string(" index '") + index_text + "' is not one of the " +
                      std::to_string(defined) + " vertices defined so far");
        }
        if (slash != std::string::npos) {
          const std::size_t slash2 = corner.find('/', slash + 1);
          const std::string vt = corner.substr(
              slash + 1, slash2 == std::string::npos ? std::string::npos : slash2 - slash - 1);
          if (!vt.empty() || slash2 == std::string::npos)
            check_index(vt, textures, "texture coordinate", t[k].column + slash + 1);
          if (slash2 != std::string::npos) {
            const std::string vn = corner.substr(slash2 + 1);
            check_index(vn, normals, "normal", t[k].column + slash2 + 1);
          }
        }
        if (kind != 'f') continue;
        // One point per corner, in the order the faces use them (from_soup merges the corners
        // that share a position), as for OFF.
        const long long v = index > 0 ? index - 1 : defined + index;
        polygon.push_back(out.points.size());
        out.points.push_back(vertices[static_cast<std::size_t>(v)]);
      }
      if (kind == 'f') {
        out.polygons.push_back(std::move(polygon));
        ++faces;
      }
    }
  }
  if (vertices.empty() || faces == 0) {
    fail_at(path, std::max<std::size_t>(number, 1), 1,
            std::string("the file defines no ") +
                (vertices.empty() ? "vertex ('v x y z' lines)" : "face ('f i j k' lines)"));
  }
}

/// `word` in any case: for the keywords assimp skips without reading (outer, loop, endloop,
/// endfacet).
bool keyword_is(const Token& t, const char* word) {
  if (t.text.size() != std::strlen(word)) return false;
  for (std::size_t i = 0; i < t.text.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(t.text[i])) != word[i]) return false;
  }
  return true;
}

/// Exactly `word`: assimp finds solid, facet, normal, vertex and endsolid case-sensitively and
/// skips any other spelling, so a 'veRtex' left a facet short after this check passed it, and
/// assimp failed and leaked (tests/fuzz/crashes/stl_ascii/).
bool keyword_exact(const Token& t, const char* word) {
  return t.text == word;
}

/// ASCII STL: one or more `solid [name]` ... `endsolid [name]` blocks of facets, each
/// `facet normal nx ny nz` `outer loop` three `vertex x y z` `endloop` `endfacet`.
void check_ascii_stl(const std::filesystem::path& path, std::ifstream& in, MeshSoup& out) {
  TokenReader r(path, in, 0);
  const auto expect = [&](const char* word, const std::string& where) {
    const Token t = r.require("'" + std::string(word) + "' " + where);
    const bool read_by_assimp =
        std::strcmp(word, "normal") == 0 || std::strcmp(word, "vertex") == 0;
    if (!(read_by_assimp ? keyword_exact(t, word) : keyword_is(t, word)))
      r.fail(t, "expected '" + std::string(word) + "' " + where + ", found '" + t.text + "'");
  };
  // assimp reads a keyword's three numbers on the keyword's own line (tests/fuzz/crashes/
  // stl_ascii/: numbers split over lines made it fail, and leak, after this check passed).
  const auto numbers = [&](const std::string& what) {
    const std::size_t keyword_line = r.line();
    std::array<double, 3> x{};
    for (int k = 0; k < 3; ++k) {
      const Token t = r.require("the three numbers of " + what);
      if (r.line() != keyword_line)
        r.fail(t, "the three numbers of " + what + " must be on the line of their keyword");
      if (!parse_finite_double(t.text, x[static_cast<std::size_t>(k)]))
        r.fail(t, "'" + t.text + "' " + number_fault(t.text) + " (" + what + ")");
    }
    return x;
  };
  Token t;
  std::size_t facets = 0;
  while (r.next(t)) {  // one solid per turn
    if (!keyword_exact(t, "solid")) r.fail(t, "expected 'solid', found '" + t.text + "'");
    // assimp takes the one word after 'solid' on its line as the name (refusing 1024 bytes or
    // more, after allocating: a leak) and reads on from there as everywhere: it skips words it
    // does not know but acts on 'facet', 'vertex' and a word starting with 'endsolid'. So the
    // words after the name are the name's to us too unless they are one of those, where the
    // check goes on as assimp does (a 'facet' in a "name" was parsed by assimp, failed and
    // leaked: tests/fuzz/crashes/stl_ascii/).
    bool keyword_on_solid_line = false;
    if (r.more_on_line()) {
      Token word;
      r.next(word);
      if (word.text.size() >= 1024)
        r.fail(word, "the solid's name is " + std::to_string(word.text.size()) +
                         " bytes long; assimp takes at most 1023");
      while (!keyword_on_solid_line && r.more_on_line()) {
        r.next(word);
        keyword_on_solid_line = word.text == "facet" || word.text == "vertex" ||
                                word.text.compare(0, 8, "endsolid") == 0;
        if (keyword_on_solid_line) t = word;
      }
    }
    for (;;) {
      if (!keyword_on_solid_line) t = r.require("'endsolid'");
      keyword_on_solid_line = false;
      if (keyword_exact(t, "endsolid")) break;
      if (!keyword_exact(t, "facet"))
        r.fail(t, "expected 'facet' or 'endsolid', found '" + t.text + "'");
      const std::string facet = "facet " + std::to_string(++facets);
      const std::size_t facet_line = r.line();
      expect("normal", "after 'facet'");
      if (r.line() != facet_line)
        fail_at(path, r.line(), 1, "'normal' of " + facet + " must be on the line of 'facet'");
      numbers("the normal of " + facet);
      expect("outer", "in " + facet);
      expect("loop", "after 'outer'");
      std::vector<std::size_t> triangle;
      for (int v = 1; v <= 3; ++v) {
        expect("vertex", "(vertex " + std::to_string(v) + " of " + facet + ")");
        triangle.push_back(out.points.size());
        out.points.push_back(numbers("vertex " + std::to_string(v) + " of " + facet));
      }
      out.polygons.push_back(std::move(triangle));
      const Token end = r.require("'endloop' in " + facet);
      if (keyword_exact(end, "vertex"))
        r.fail(end, facet + " has more than three vertices", "triangulate the mesh before export");
      if (!keyword_is(end, "endloop"))
        r.fail(end, "expected 'endloop' in " + facet + ", found '" + end.text + "'");
      expect("endfacet", "after 'endloop'");
    }
    r.skip_line();  // the solid's name again
  }
}

/// The little-endian float32 at `p`.
double float_le(const unsigned char* p) {
  const std::uint32_t bits = std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 |
                             std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
  float f = 0;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

/// Binary STL after its 84-byte header: `triangles` records of 50 bytes (a normal, three
/// vertices, a 2-byte attribute), the normals ignored.
void read_binary_stl(const std::filesystem::path& path, std::ifstream& in, std::uint32_t triangles,
                     MeshSoup& out) {
  out.points.reserve(3 * std::size_t(triangles));
  out.polygons.reserve(triangles);
  std::array<unsigned char, 50> record{};
  for (std::uint32_t t = 0; t < triangles; ++t) {
    in.read(reinterpret_cast<char*>(record.data()), record.size());
    const std::uint64_t at = 84 + 50ull * t;
    if (in.gcount() != static_cast<std::streamsize>(record.size()))
      throw InputError(path.string() + ": byte " + std::to_string(at) +
                       ": the file ends inside triangle " + std::to_string(t + 1) +
                       " (truncated?): re-export it");
    std::vector<std::size_t> triangle;
    for (int v = 0; v < 3; ++v) {
      const unsigned char* p = record.data() + 12 + 12 * v;
      const std::array<double, 3> x = {float_le(p), float_le(p + 4), float_le(p + 8)};
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(x[std::size_t(k)]))
          throw InputError(path.string() + ": byte " + std::to_string(at + 12 + 12 * v + 4 * k) +
                           ": vertex " + std::to_string(v + 1) + " of triangle " +
                           std::to_string(t + 1) + " has a non-finite coordinate; " +
                           detail::kMeshFix);
      triangle.push_back(out.points.size());
      out.points.push_back(x);
    }
    out.polygons.push_back(std::move(triangle));
  }
}

/// STL: binary when the size matches the triangle count at byte 80 (a binary header may
/// itself start with "solid"), else ASCII when it starts with "solid", else a broken binary.
void check_stl(const std::filesystem::path& path, std::ifstream& in, MeshSoup& out) {
  std::array<char, 84> head{};
  in.read(head.data(), head.size());
  const auto got = static_cast<std::size_t>(in.gcount());
  std::error_code ec;
  const auto size = static_cast<std::uintmax_t>(std::filesystem::file_size(path, ec));
  std::uint32_t triangles = 0;  // little-endian at byte 80
  if (got == head.size()) {
    for (int b = 3; b >= 0; --b)
      triangles = (triangles << 8) | static_cast<unsigned char>(head[80 + b]);
    if (size == 84 + 50ull * triangles) {
      read_binary_stl(path, in, triangles, out);
      return;
    }
  }
  std::size_t first = 0;
  while (first < got && std::isspace(static_cast<unsigned char>(head[first]))) ++first;
  if (got - first >= 5 && std::equal(head.begin() + first, head.begin() + first + 5, "solid")) {
    in.clear();
    in.seekg(0);
    check_no_nul(path, in);
    check_ascii_stl(path, in, out);
    return;
  }
  if (got < head.size()) {
    throw InputError(path.string() + ": byte " + std::to_string(got) +
                     ": a binary STL needs an 84-byte header and an ASCII STL starts with "
                     "'solid'; the file is neither (truncated?): re-export it");
  }
  throw InputError(path.string() + ": byte 80: the binary STL header declares " +
                   std::to_string(triangles) + " triangles, which take " +
                   std::to_string(84 + 50ull * triangles) + " bytes, but the file has " +
                   std::to_string(size) + " (truncated, or not STL): re-export it");
}

}  // namespace

namespace {

std::ifstream open_mesh(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open mesh file '" + path.string() + "'; check its permissions");
  return in;
}

}  // namespace

MeshSoup read_off_soup(const std::filesystem::path& path) {
  std::ifstream in = open_mesh(path);
  check_no_nul(path, in);
  MeshSoup out;
  check_off(path, in, out);
  return out;
}

MeshSoup read_obj_soup(const std::filesystem::path& path) {
  std::ifstream in = open_mesh(path);
  check_no_nul(path, in);
  MeshSoup out;
  read_obj(path, in, out);
  return out;
}

MeshSoup read_stl_soup(const std::filesystem::path& path) {
  std::ifstream in = open_mesh(path);
  MeshSoup out;
  check_stl(path, in, out);
  return out;
}

}  // namespace workspan
