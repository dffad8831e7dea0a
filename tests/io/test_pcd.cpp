// SPDX-License-Identifier: GPL-3.0-or-later
// PCD files, read by workspan's own reader (io/points.cpp): binary and binary_compressed (LZF)
// bodies to the bytes, ascii values as PCL's reader read them, and every file PCL's reader
// would have read differently refused with its place.
#include <catch2/catch.hpp>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "io/points.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::PointSet;
using workspan::read_point_file;
using workspan::test::error_of;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

std::string header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, int points, const std::string& data) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type +
         "\nCOUNT " + count + "\nWIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " +
         data + "\n";
}

template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);  // PCD binary: the machine's order
}

/// LZF as the format describes it (a greedy encoder for the tests): literal runs of up to 32
/// bytes, copies of 3 to 264 bytes from up to 8192 back, overlapping ones included.
std::string lzf_encode(const std::string& in) {
  std::string out, literal;
  const auto flush = [&] {
    for (std::size_t at = 0; at < literal.size(); at += 32) {
      const std::size_t n = std::min<std::size_t>(32, literal.size() - at);
      out += static_cast<char>(n - 1);
      out += literal.substr(at, n);
    }
    literal.clear();
  };
  std::size_t i = 0;
  while (i < in.size()) {
    std::size_t best = 0, back = 0;
    for (std::size_t b = 1; b <= std::min<std::size_t>(i, 8192); ++b) {
      std::size_t n = 0;
      while (n < 264 && i + n < in.size() && in[i + n] == in[i + n - b]) ++n;
      if (n > best) best = n, back = b;
    }
    if (best < 3) {
      literal += in[i++];
      continue;
    }
    flush();
    const std::size_t length = best - 2, offset = back - 1;
    out += static_cast<char>((std::min<std::size_t>(length, 7) << 5) | (offset >> 8));
    if (length >= 7) out += static_cast<char>(length - 7);
    out += static_cast<char>(offset & 0xff);
    i += best;
  }
  flush();
  return out;
}

/// binary_compressed data: the two sizes, then `plain` in LZF.
std::string compressed(const std::string& plain) {
  const std::string packed = lzf_encode(plain);
  std::string out;
  put(out, static_cast<std::uint32_t>(packed.size()));
  put(out, static_cast<std::uint32_t>(plain.size()));
  return out + packed;
}

/// A PCD file that PCL 1.13's PCDWriter::writeBinaryCompressed wrote (a throwaway program):
/// 40 points, x = 0.25 (i % 8), y = -0.5, z = i / 3 (floats), t = 0.01 i (double), ring =
/// i % 4 (uint16); its body without the zeros PCL pads the file with.
const char kPclCompressed[] =
    "\xba\x01\x00\x00\x70\x03\x00\x00\x01\x00\x00\x40\x00\x01\x80\x3e\x20\x05\x03"
    "\x3f\x00\x00\x40\x20\x03\x00\x80\x20\x03\x00\xa0\x20\x03\x00\xc0\x20\x03\x00"
    "\xe0\x20\x03\x40\x00\xe0\x74\x1f\x00\xbf\x20\x81\xe0\x93\x03\x07\x00\xab\xaa"
    "\xaa\x3e\xab\xaa\x2a\x21\x2b\x01\x80\x3f\x20\x0b\x03\x3f\x55\x55\xd5\x20\x0b"
    "\x05\x00\x40\x55\x55\x15\x40\x20\x17\x00\x40\x20\x0a\x20\x0b\x00\x55\x20\x0b"
    "\x00\x6a\x20\x0b\x00\x80\x20\x07\x00\x8a\x20\x0f\x00\x95\x20\x0b\x00\xa0\x20"
    "\x0b\x00\xaa\x20\x0b\x00\xb5\x20\x0b\x00\xc0\x20\x0b\x00\xca\x20\x0b\x00\xd5"
    "\x20\x0b\x00\xe0\x20\x0b\x00\xea\x20\x0b\x00\xf5\x20\x0b\x0c\x00\x41\x55\x55"
    "\x05\x41\xab\xaa\x0a\x41\x00\x00\x10\x20\x0b\x00\x15\x20\x0b\x00\x1a\x20\x0b"
    "\x00\x20\x20\x0b\x00\x25\x20\x0b\x00\x2a\x20\x0b\x00\x30\x20\x0b\x00\x35\x20"
    "\x0b\x00\x3a\x20\x0b\x00\x40\x20\x0b\x00\x45\x20\x0b\x00\x4a\x20\x0b\x00\x50"
    "\x20\x03\x80\x00\x07\x7b\x14\xae\x47\xe1\x7a\x84\x3f\x80\x07\x08\x94\x3f\xb8"
    "\x1e\x85\xeb\x51\xb8\x9e\xa0\x0f\x03\xa4\x3f\x9a\x99\x40\x00\x00\xa9\xa0\x17"
    "\x03\xae\x3f\xec\x51\x40\x21\x00\xb1\xa0\x1f\x08\xb4\x3f\x0a\xd7\xa3\x70\x3d"
    "\x0a\xb7\xa0\x27\x08\xb9\x3f\x29\x5c\x8f\xc2\xf5\x28\xbc\xa0\x2f\x02\xbe\x3f"
    "\xa4\x20\x1d\x02\xd7\xa3\xc0\xa0\x37\x02\xc1\x3f\x33\x60\x00\x00\xc3\xa0\x3f"
    "\x04\xc4\x3f\xc3\xf5\x28\x20\x31\x00\xc5\xa0\x47\x02\xc7\x3f\x52\x40\x5e\x01"
    "\x51\xc8\xa0\x4f\x03\xc9\x3f\xe1\x7a\x40\xa0\x00\xca\xa0\x57\x03\xcc\x3f\x71"
    "\x3d\x20\x4e\x01\x70\xcd\xa0\x5f\x00\xce\x41\x4f\x20\x00\x00\xd0\xa0\x67\x02"
    "\xd0\x3f\x48\x60\x30\x00\xd1\xa0\x6f\x01\xd1\x3f\x40\x8d\x02\x5c\x8f\xd2\xa0"
    "\x77\x01\xd3\x3f\x60\xae\x01\xd7\xd3\xa0\x7f\x02\xd4\x3f\x1f\x40\xee\x01\x1e"
    "\xd5\xa0\x87\x03\xd5\x3f\x67\x66\x40\x00\x00\xd6\xa0\x8f\x01\xd7\x3f\x41\x1d"
    "\x02\x14\xae\xd7\xa0\x97\x02\xd8\x3f\xf6\x20\x4d\x02\xc2\xf5\xd8\x20\x77\x04"
    "\x01\x00\x02\x00\x03\x20\x7b\xe0\x3b\x07\x01\x03\x00";

}  // namespace

TEST_CASE("pcd: binary_compressed data PCL's writer wrote reads to its values", "[io][pcd]") {
  ScratchDir dir;
  write_text(dir / "pcl.pcd",
             "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z t ring\n"
             "SIZE 4 4 4 8 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 40\nHEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 40\nDATA binary_compressed\n" +
                 std::string(kPclCompressed, sizeof kPclCompressed - 1));
  const PointSet s = read_point_file(dir / "pcl.pcd");
  REQUIRE(s.positions.rows() == 40);
  REQUIRE(s.extra_names == std::vector<std::string>{"t", "ring"});
  for (int i = 0; i < 40; ++i) {
    CAPTURE(i);
    CHECK(s.positions(i, 0) == 0.25f * static_cast<float>(i % 8));
    CHECK(s.positions(i, 1) == -0.5);
    CHECK(s.positions(i, 2) == static_cast<float>(i) / 3.0f);
    CHECK(s.extra(i, 0) == 0.01 * i);
    CHECK(s.extra(i, 1) == i % 4);
  }
}

TEST_CASE("pcd: binary and binary_compressed bodies read every type, count and padding",
          "[io][pcd]") {
  ScratchDir dir;
  std::mt19937_64 rng(4);
  const int n = 300;
  // x y z float, i int16 x 2, a padding byte (binary only), t double; runs of repeated values
  // give the encoder overlapping copies.
  std::vector<float> x(n), y(n), z(n);
  std::vector<std::int16_t> i0(n), i1(n);
  std::vector<double> t(n);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int k = 0; k < n; ++k) {
    x[k] = u(rng);
    y[k] = k < 150 ? 0.5f : u(rng);
    z[k] = static_cast<float>(k % 7);
    i0[k] = static_cast<std::int16_t>(rng());
    i1[k] = static_cast<std::int16_t>(-k);
    t[k] = 0.001 * k;
  }
  std::string binary, fields;
  for (int k = 0; k < n; ++k) {
    put(binary, x[k]);
    put(binary, y[k]);
    put(binary, z[k]);
    put(binary, i0[k]);
    put(binary, i1[k]);
    put(binary, static_cast<std::uint8_t>(0xAB));
    put(binary, t[k]);
  }
  for (int k = 0; k < n; ++k) put(fields, x[k]);
  for (int k = 0; k < n; ++k) put(fields, y[k]);
  for (int k = 0; k < n; ++k) put(fields, z[k]);
  for (int k = 0; k < n; ++k) put(fields, i0[k]), put(fields, i1[k]);
  for (int k = 0; k < n; ++k) put(fields, t[k]);
  write_text(
      dir / "b.pcd",
      header("x y z i _ t", "4 4 4 2 1 8", "F F F I U F", "1 1 1 2 1 1", n, "binary") + binary);
  write_text(dir / "c.pcd",
             header("x y z i t", "4 4 4 2 8", "F F F I F", "1 1 1 2 1", n, "binary_compressed") +
                 compressed(fields));
  for (const char* name : {"b.pcd", "c.pcd"}) {
    CAPTURE(name);
    const PointSet s = read_point_file(dir / name);
    REQUIRE(s.positions.rows() == n);
    REQUIRE(s.extra_names == std::vector<std::string>{"i_0", "i_1", "t"});
    bool same = true;
    for (int k = 0; k < n; ++k) {
      same = same && s.positions(k, 0) == x[k] && s.positions(k, 1) == y[k] &&
             s.positions(k, 2) == z[k] && s.extra(k, 0) == i0[k] && s.extra(k, 1) == i1[k] &&
             s.extra(k, 2) == t[k];
    }
    CHECK(same);
  }
  // Binary data whose first bytes spell a header keyword is data (PCL's reader took it for a
  // header line and crashed: tests/fuzz/crashes/pcd/).
  std::string fields_line = "FIELDS\n" + std::string(5, '\0');
  write_text(dir / "k.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 1, "binary") + fields_line);
  CHECK(read_point_file(dir / "k.pcd").positions.rows() == 1);
}

TEST_CASE("pcd: ascii values read as PCL's reader read them", "[io][pcd]") {
  ScratchDir dir;
  // A float field rounds the decimal to float once; a double keeps it; integers, with a sign
  // or a ".0", and a padding field's values are read; CRLF lines and blank lines after the
  // points are fine.
  write_text(dir / "a.pcd", header("x y z i _", "4 8 4 2 1", "F F F I U", "1 1 1 1 1", 2, "ascii") +
                                "0.1 0.1 1e-40\t+7 1\r\n-3.4028234e38 1e-300 -0 -32768.0 9\n\n \n");
  const PointSet s = read_point_file(dir / "a.pcd");
  CHECK(s.positions(0, 0) == static_cast<double>(0.1f));
  CHECK(s.positions(0, 1) == 0.1);
  float tiny = 0;
  const char* text = "1e-40";
  std::from_chars(text, text + 5, tiny);
  CHECK(s.positions(0, 2) == static_cast<double>(tiny));
  CHECK(s.extra(0, 0) == 7);
  CHECK(s.positions(1, 0) == static_cast<double>(-3.4028234e38f));
  CHECK(s.extra(1, 0) == -32768);
}

TEST_CASE("pcd: what PCL's reader read otherwise, or not at all, is refused at its place",
          "[io][pcd]") {
  ScratchDir dir;
  const auto ascii = [&](const std::string& name, const std::string& rows,
                         const std::string& type = "F F F", int points = 2) {
    write_text(dir / name, header("x y z", "4 4 4", type, "1 1 1", points, "ascii") + rows);
    return error_of([&] { read_point_file(dir / name); });
  };
  // Line 12 is the first point (the header above has 11 lines).
  CHECK_THAT(ascii("half.pcd", "1 2 3\n1.0000000596046447753906251 2 3\n"),
             Contains("half.pcd:13:1:") && Contains("halfway between two floats"));
  CHECK_THAT(ascii("exp.pcd", "1 2 3\n1 2 1e2\n", "F F I"),
             Contains("exp.pcd:13:3:") && Contains("'1e2' is not written as an integer"));
  CHECK_THAT(ascii("blank.pcd", "1 2 3\n \n4 5 6\n"),
             Contains("blank.pcd:13:") && Contains("a line of blanks among the points"));
  CHECK_THAT(ascii("cr.pcd", "1 2 3\r\n\r\n4 5 6\r\n"), Contains("cr.pcd:13:"));
  CHECK_THAT(ascii("vt.pcd", "1 2 3\n4\v5 6\n"),
             Contains("vt.pcd:13:2:") && Contains("vertical tab or form feed between two values"));
  CHECK(ascii("vt_ok.pcd", "1 2 3\n4 \v5 6\n").empty());  // one value to PCL too
  CHECK_THAT(ascii("many.pcd", "1 2 3\n", "F F F", 100),
             Contains("many.pcd") && Contains("100 points of 3 values cannot fit"));
  write_text(dir / "head.pcd",
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
             "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA \vascii\n1 2 3\n");
  CHECK_THAT(error_of([&] { read_point_file(dir / "head.pcd"); }),
             Contains("head.pcd:9:6:") && Contains("vertical tab or form feed in a PCD header"));
  // PCL reads WIDTH, HEIGHT and POINTS with >> into an int, which stops at a point or an
  // exponent: 'POINTS 1e1' was 10 points here, 1 to PCL.
  const std::string good =
      header("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + "1 2 3\n4 5 6\n";
  for (const auto& [from, to, line] :
       {std::tuple<std::string, std::string, int>{"POINTS 2", "POINTS 2e0", 10},
        {"WIDTH 2", "WIDTH 2.0", 7},
        {"HEIGHT 1", "HEIGHT +1", 8}}) {
    INFO(to);
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    write_text(dir / "count.pcd", text);
    CHECK_THAT(error_of([&] { read_point_file(dir / "count.pcd"); }),
               Contains("count.pcd:" + std::to_string(line) + ": ") &&
                   Contains("needs one whole number written in digits"));
  }
  write_text(dir / "count.pcd", good);
  CHECK(read_point_file(dir / "count.pcd").positions.rows() == 2);

  // binary_compressed: padding, corrupt LZF data, sizes LZF cannot reach.
  const std::string plain(12, '\x01');
  write_text(dir / "pad.pcd",
             header("x y z _", "4 4 4 1", "F F F U", "1 1 1 1", 1, "binary_compressed") +
                 compressed(plain + "x"));
  CHECK_THAT(error_of([&] { read_point_file(dir / "pad.pcd"); }),
             Contains("pad.pcd:3:") && Contains("padding field '_' in binary_compressed"));
  const std::string head = header("x y z", "4 4 4", "F F F", "1 1 1", 1, "binary_compressed");
  std::string bad = compressed(plain);
  bad[8] = '\x1f';  // a literal run of 32 bytes, past the end of the data
  write_text(dir / "lzf.pcd", head + bad);
  CHECK_THAT(error_of([&] { read_point_file(dir / "lzf.pcd"); }),
             Contains("lzf.pcd': byte " + std::to_string(head.size() + 8) + ":") &&
                 Contains("does not decode to the 12 bytes"));
  std::string back = compressed(plain);
  back[8] = '\x20';  // a copy from before the start of the output
  write_text(dir / "back.pcd", head + back);
  CHECK_THAT(error_of([&] { read_point_file(dir / "back.pcd"); }), Contains("does not decode"));
  std::string sizes;
  put(sizes, std::uint32_t{0});
  put(sizes, std::uint32_t{12});
  write_text(dir / "empty.pcd", head + sizes);
  CHECK_THAT(error_of([&] { read_point_file(dir / "empty.pcd"); }),
             Contains("empty.pcd") && Contains("sizes do not match"));
}
