#pragma once
/// @file The scene font: DejaVu Sans (regular and bold) through FreeType. Measures text
/// (TextMetrics) and lays out labels as textured quads over a CPU glyph atlas that the canvas
/// uploads to a GL texture. Needs no GL itself.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include "render/scene/scene.hpp"
#include "render/scene/tessellate.hpp"

namespace skelarm::render {

/// The regular font file: $SKELARM_FONT when set, else SKELARM_FONT_DIR/DejaVuSans.ttf.
std::filesystem::path default_font_path();

/// A square 8-bit coverage texture of rasterised glyphs, packed in shelves.
struct GlyphAtlas {
  static constexpr int kSize = 1024;  ///< texels per side
  std::vector<std::uint8_t> alpha = std::vector<std::uint8_t>(kSize * kSize, 0);
  int dirty_y0{0}, dirty_y1{0};  ///< rows changed since the last upload: [y0, y1)
};

class Font final : public TextMetrics {
 public:
  /// Regular from `regular`; bold from the sibling "<stem>-Bold<ext>" when it exists, else
  /// the regular face. Throws std::runtime_error naming the path when a file is missing or
  /// unreadable.
  explicit Font(const std::filesystem::path& regular = default_font_path());
  ~Font() override;
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// Advance width (px) including kerning; linear in size_px (unhinted advances).
  double width(std::string_view text, double size_px, bool bold = false) const override;
  double ascent(double size_px) const override;
  double descent(double size_px) const override;

  /// Append the label's glyph quads (anchor already in pixels), rasterising new glyphs into the
  /// atlas. Returns false when the atlas filled up and was emptied: the quads appended earlier
  /// in this frame are then stale and the caller must redo the frame.
  bool append(const Text& text, Vec2 anchor_px, Mesh& mesh);

  /// Whether the (regular or bold) face has a glyph for `code_point` (else it draws a box).
  bool has_glyph(char32_t code_point, bool bold = false) const;

  GlyphAtlas& atlas() { return atlas_; }
  const std::filesystem::path& regular_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GlyphAtlas atlas_;
};

/// Decode one code point from UTF-8 at `pos` (advanced past it); malformed input gives
/// U+FFFD and skips one byte.
char32_t next_code_point(std::string_view text, std::size_t& pos);

}  // namespace skelarm::render
