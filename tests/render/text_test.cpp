// Tests of render/text.cpp (no GL): UTF-8 decoding, FreeType font metrics and glyphs, the
// font file's location.

#include "render/text.hpp"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("UTF-8 decoding of Latin-1 and Greek label text", "[render_core][text]") {
  const std::string text = "τµ²°·–A";
  const std::vector<char32_t> expected{0x3C4, 0xB5, 0xB2, 0xB0, 0xB7, 0x2013, 'A'};
  std::vector<char32_t> got;
  for (std::size_t pos = 0; pos < text.size();)
    got.push_back(skelarm::render::next_code_point(text, pos));
  CHECK(got == expected);
  // A lone continuation byte and a truncated sequence become U+FFFD, one byte each.
  const std::string bad = "\x80x\xCE";
  std::size_t pos = 0;
  CHECK(skelarm::render::next_code_point(bad, pos) == 0xFFFD);
  CHECK(skelarm::render::next_code_point(bad, pos) == U'x');
  CHECK(skelarm::render::next_code_point(bad, pos) == 0xFFFD);
  CHECK(pos == bad.size());
}

TEST_CASE("the FreeType font measures text linearly in size and has the label glyphs",
          "[render_core][text]") {
  const skelarm::render::Font font;
  for (const char32_t c : {U'τ', U'µ', U'²', U'°', U'·', U'–', U'A'}) {
    INFO("U+" << std::hex << static_cast<unsigned>(c));
    CHECK(font.has_glyph(c));
    CHECK(font.has_glyph(c, true));
  }
  const std::string label = "joint error τ (N·m²)";
  // Unhinted advances: exact scaling up to rounding of the products.
  CHECK_THAT(font.width(label, 28.0), WithinRel(2.0 * font.width(label, 14.0), 1e-12));
  CHECK(font.width(label, 14.0, true) > font.width(label, 14.0));
  CHECK(font.width("", 14.0) == 0.0);
  // A font's ascent + descent is about one em (DejaVu: 1.164 em).
  CHECK_THAT(font.ascent(10.0) + font.descent(10.0), WithinAbs(11.64, 0.5));
}

TEST_CASE("a missing font file is an error naming the path", "[render_core][text]") {
  CHECK_THROWS_WITH(skelarm::render::Font("/nonexistent/NoSuchFont.ttf"),
                    Contains("font file not found: /nonexistent/NoSuchFont.ttf"));
  // SKELARM_FONT overrides the compiled-in folder.
  const char* old = std::getenv("SKELARM_FONT");
  const std::string saved = old ? old : "";
  setenv("SKELARM_FONT", "/nonexistent/Override.ttf", 1);
  CHECK(skelarm::render::default_font_path() == "/nonexistent/Override.ttf");
  CHECK_THROWS_WITH(skelarm::render::Font(), Contains("/nonexistent/Override.ttf"));
  if (old) {
    setenv("SKELARM_FONT", saved.c_str(), 1);
  } else {
    unsetenv("SKELARM_FONT");
  }
}
