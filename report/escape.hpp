#pragma once
/// @file Escaping text for the markup report/ writes: HTML pages and JUnit XML.

#include <string>
#include <string_view>

namespace skelarm::report {

/// Which markup the escaped text goes into.
enum class Markup {
  /// HTML element text or a quoted attribute: & < > " ' as references (' as &#39;), every
  /// other byte as it is.
  html,
  /// XML 1.0 character data: & < > " ' as references (' as &apos;), CR as &#13; (parsers
  /// normalise a literal one away); bytes that are not valid UTF-8 or not an XML 1.0 Char
  /// become U+FFFD.
  xml_text,
  /// A double-quoted XML attribute value: as xml_text, and tab and newline as &#9; and &#10;
  /// (a literal one would be normalised to a space).
  xml_attribute,
};

/// `text` escaped for `markup`.
std::string escape(std::string_view text, Markup markup);

}  // namespace skelarm::report
