// FreeType font, metrics and glyph atlas (see text.hpp).

#include "render/text.hpp"

#include "render/scene/text_baseline.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_ADVANCES_H

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <unordered_map>

#ifndef SKELARM_FONT_DIR
#define SKELARM_FONT_DIR "/usr/share/fonts/truetype/dejavu"
#endif

namespace skelarm::render {
namespace {

// Atlas texels between glyphs, so linear filtering never reads a neighbour.
constexpr int kPad = 1;
// The opaque block solid geometry samples (top-left corner of the atlas).
constexpr int kSolidBlock = 4;

long round_to_long(double v) {
  return std::lround(v);
}

struct Glyph {
  int ax{0}, ay{0};     // atlas position of the bitmap's top-left texel
  int w{0}, h{0};       // bitmap size (0 for blanks)
  int left{0}, top{0};  // bitmap offset from the pen position (top is up)
};

struct Face {
  FT_Face face{nullptr};
  long size_26_6{-1};  // the char size currently set on `face`
  // code point → (glyph index, advance in font units)
  std::unordered_map<char32_t, std::pair<FT_UInt, long>> advances;
};

std::string ft_error(FT_Error e) {
  const char* s = FT_Error_String(e);
  return s ? std::string(s) : "FreeType error " + std::to_string(e);
}

}  // namespace

std::filesystem::path default_font_path() {
  if (const char* env = std::getenv("SKELARM_FONT"); env != nullptr && *env != '\0') return env;
  return std::filesystem::path(SKELARM_FONT_DIR) / "DejaVuSans.ttf";
}

char32_t next_code_point(std::string_view s, std::size_t& pos) {
  constexpr char32_t kReplacement = 0xFFFD;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char b0 = byte(pos);
  int extra = 0;
  char32_t cp = 0;
  if (b0 < 0x80) {
    ++pos;
    return b0;
  } else if ((b0 & 0xE0) == 0xC0) {
    extra = 1;
    cp = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    extra = 2;
    cp = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    extra = 3;
    cp = b0 & 0x07;
  } else {
    ++pos;
    return kReplacement;
  }
  if (pos + extra >= s.size()) {  // truncated sequence
    ++pos;
    return kReplacement;
  }
  for (int k = 1; k <= extra; ++k) {
    if ((byte(pos + k) & 0xC0) != 0x80) {
      ++pos;
      return kReplacement;
    }
    cp = (cp << 6) | (byte(pos + k) & 0x3F);
  }
  pos += extra + 1;
  return cp;
}

struct Font::Impl {
  FT_Library library{nullptr};
  Face regular, bold;
  bool bold_is_regular{false};
  std::filesystem::path regular_path;
  std::unordered_map<std::uint64_t, Glyph> glyphs;  // (glyph, size, bold) → atlas entry
  int shelf_x{0}, shelf_y{0}, shelf_h{0};

  ~Impl() {
    if (bold.face && !bold_is_regular) FT_Done_Face(bold.face);
    if (regular.face) FT_Done_Face(regular.face);
    if (library) FT_Done_FreeType(library);
  }

  void open(Face& f, const std::filesystem::path& path) {
    if (!std::filesystem::exists(path))
      throw std::runtime_error("font file not found: " + path.string() +
                               " (install fonts-dejavu-core or set SKELARM_FONT to a .ttf file)");
    if (const FT_Error e = FT_New_Face(library, path.c_str(), 0, &f.face))
      throw std::runtime_error("cannot load font " + path.string() + ": " + ft_error(e));
  }

  Face& face(bool want_bold) { return want_bold && !bold_is_regular ? bold : regular; }
  const Face& face(bool want_bold) const { return want_bold && !bold_is_regular ? bold : regular; }

  std::pair<FT_UInt, long> advance(Face& f, char32_t cp) const {
    if (const auto it = f.advances.find(cp); it != f.advances.end()) return it->second;
    const FT_UInt g = FT_Get_Char_Index(f.face, cp);
    FT_Fixed units = 0;
    FT_Get_Advance(f.face, g, FT_LOAD_NO_SCALE, &units);
    return f.advances.emplace(cp, std::pair<FT_UInt, long>{g, units}).first->second;
  }

  long kerning(const Face& f, FT_UInt left, FT_UInt right) const {
    if (left == 0 || !FT_HAS_KERNING(f.face)) return 0;
    FT_Vector k{0, 0};
    FT_Get_Kerning(f.face, left, right, FT_KERNING_UNSCALED, &k);
    return k.x;
  }

  double units_width(Face& f, std::string_view text) const {
    long units = 0;
    FT_UInt prev = 0;
    for (std::size_t pos = 0; pos < text.size();) {
      const auto [g, adv] = advance(f, next_code_point(text, pos));
      units += kerning(f, prev, g) + adv;
      prev = g;
    }
    return static_cast<double>(units);
  }

  void reset_atlas(GlyphAtlas& atlas) {
    glyphs.clear();
    std::fill(atlas.alpha.begin(), atlas.alpha.end(), 0);
    for (int y = 0; y < kSolidBlock; ++y)
      for (int x = 0; x < kSolidBlock; ++x)
        atlas.alpha[y * GlyphAtlas::kSize + x] = 255;
    shelf_x = kSolidBlock + kPad;
    shelf_y = 0;
    shelf_h = kSolidBlock;
    atlas.dirty_y0 = 0;
    atlas.dirty_y1 = GlyphAtlas::kSize;
  }

  // The atlas entry of glyph g at size_26_6; nullptr when the atlas is full.
  const Glyph* glyph(GlyphAtlas& atlas, FT_UInt g, long size_26_6, bool want_bold) {
    const std::uint64_t key = (static_cast<std::uint64_t>(g) << 32) |
                              (static_cast<std::uint64_t>(size_26_6) << 1) | (want_bold ? 1 : 0);
    if (const auto it = glyphs.find(key); it != glyphs.end()) return &it->second;
    Face& f = face(want_bold);
    if (f.size_26_6 != size_26_6) {
      if (const FT_Error e = FT_Set_Char_Size(f.face, 0, size_26_6, 72, 72))
        throw std::runtime_error("FreeType cannot set size " + std::to_string(size_26_6 / 64.0) +
                                 " px: " + ft_error(e));
      f.size_26_6 = size_26_6;
    }
    // Light hinting sharpens horizontal stems without changing the advances.
    if (const FT_Error e = FT_Load_Glyph(f.face, g, FT_LOAD_TARGET_LIGHT))
      throw std::runtime_error("FreeType cannot load glyph " + std::to_string(g) + ": " +
                               ft_error(e));
    if (const FT_Error e = FT_Render_Glyph(f.face->glyph, FT_RENDER_MODE_NORMAL))
      throw std::runtime_error("FreeType cannot render glyph " + std::to_string(g) + ": " +
                               ft_error(e));
    const FT_Bitmap& bm = f.face->glyph->bitmap;
    Glyph out;
    out.w = static_cast<int>(bm.width);
    out.h = static_cast<int>(bm.rows);
    out.left = f.face->glyph->bitmap_left;
    out.top = f.face->glyph->bitmap_top;
    if (out.w > 0 && out.h > 0) {
      if (shelf_x + out.w > GlyphAtlas::kSize) {
        shelf_y += shelf_h + kPad;
        shelf_x = 0;
        shelf_h = 0;
      }
      if (out.w > GlyphAtlas::kSize || shelf_y + out.h > GlyphAtlas::kSize) return nullptr;
      out.ax = shelf_x;
      out.ay = shelf_y;
      for (int y = 0; y < out.h; ++y) {
        const unsigned char* row = bm.buffer + static_cast<std::ptrdiff_t>(y) * bm.pitch;
        std::copy(row, row + out.w,
                  atlas.alpha.begin() +
                      static_cast<std::ptrdiff_t>(out.ay + y) * GlyphAtlas::kSize + out.ax);
      }
      if (atlas.dirty_y0 >= atlas.dirty_y1) atlas.dirty_y0 = atlas.dirty_y1 = out.ay;
      atlas.dirty_y0 = std::min(atlas.dirty_y0, out.ay);
      atlas.dirty_y1 = std::max(atlas.dirty_y1, out.ay + out.h);
      shelf_x += out.w + kPad;
      shelf_h = std::max(shelf_h, out.h);
    }
    return &glyphs.emplace(key, out).first->second;
  }
};

Font::Font(const std::filesystem::path& regular) : impl_(std::make_unique<Impl>()) {
  if (const FT_Error e = FT_Init_FreeType(&impl_->library))
    throw std::runtime_error("cannot initialise FreeType: " + ft_error(e));
  impl_->regular_path = regular;
  impl_->open(impl_->regular, regular);
  const std::filesystem::path bold =
      regular.parent_path() / (regular.stem().string() + "-Bold" + regular.extension().string());
  if (std::filesystem::exists(bold)) {
    impl_->open(impl_->bold, bold);
  } else {
    impl_->bold_is_regular = true;
  }
  impl_->reset_atlas(atlas_);
}

Font::~Font() = default;

const std::filesystem::path& Font::regular_path() const {
  return impl_->regular_path;
}

double Font::width(std::string_view text, double size_px, bool bold) const {
  Face& f = const_cast<Impl&>(*impl_).face(bold);
  return impl_->units_width(f, text) * size_px / f.face->units_per_EM;
}

bool Font::has_glyph(char32_t code_point, bool bold) const {
  return FT_Get_Char_Index(impl_->face(bold).face, code_point) != 0;
}

double Font::ascent(double size_px) const {
  const FT_Face f = impl_->regular.face;
  return static_cast<double>(f->ascender) * size_px / f->units_per_EM;
}

double Font::descent(double size_px) const {
  const FT_Face f = impl_->regular.face;
  return -static_cast<double>(f->descender) * size_px / f->units_per_EM;
}

bool Font::append(const Text& text, Vec2 anchor, Mesh& mesh) {
  if (text.text.empty() || !(text.size_px > 0.0)) return true;
  Face& f = impl_->face(text.bold);
  const double scale = text.size_px / f.face->units_per_EM;
  const double w = impl_->units_width(f, text.text) * scale;
  const double x0 = text.halign == HAlign::left     ? 0.0
                    : text.halign == HAlign::center ? -0.5 * w
                                                    : -w;
  const double asc = ascent(text.size_px), desc = descent(text.size_px);
  const double baseline = baseline_offset(text.valign, asc, desc);
  // Whole-pixel placement keeps glyph texels on pixel centres (no resampling blur), also
  // when rotated by 90°.
  const double ox = static_cast<double>(round_to_long(anchor.x));
  const double oy = static_cast<double>(round_to_long(anchor.y));
  const long base_px = round_to_long(baseline);
  const long size_26_6 = round_to_long(text.size_px * 64.0);
  const float inv = 1.0F / GlyphAtlas::kSize;
  auto corner = [&](double lx, double ly, double u, double v) {
    // Rotated counter-clockwise on screen: the text's x runs up, its "down" runs right.
    const double sx = text.rotate_90 ? ox + ly : ox + lx;
    const double sy = text.rotate_90 ? oy - lx : oy + ly;
    mesh.vertices.push_back(Vertex{static_cast<float>(sx), static_cast<float>(sy),
                                   static_cast<float>(u) * inv, static_cast<float>(v) * inv,
                                   text.color.r, text.color.g, text.color.b, 255});
  };
  long pen_units = 0;
  FT_UInt prev = 0;
  for (std::size_t pos = 0; pos < text.text.size();) {
    const auto [g, adv] = impl_->advance(f, next_code_point(text.text, pos));
    pen_units += impl_->kerning(f, prev, g);
    prev = g;
    const Glyph* glyph = impl_->glyph(atlas_, g, size_26_6, text.bold);
    if (glyph == nullptr) {
      impl_->reset_atlas(atlas_);
      return false;
    }
    if (glyph->w > 0) {
      const double lx0 = static_cast<double>(round_to_long(x0 + pen_units * scale) + glyph->left);
      const double ly0 = static_cast<double>(base_px - glyph->top);
      const double lx1 = lx0 + glyph->w, ly1 = ly0 + glyph->h;
      const double u0 = glyph->ax, v0 = glyph->ay, u1 = u0 + glyph->w, v1 = v0 + glyph->h;
      corner(lx0, ly0, u0, v0);
      corner(lx1, ly0, u1, v0);
      corner(lx1, ly1, u1, v1);
      corner(lx0, ly0, u0, v0);
      corner(lx1, ly1, u1, v1);
      corner(lx0, ly1, u0, v1);
    }
    pen_units += adv;
  }
  return true;
}

}  // namespace skelarm::render
