// Tests of report/escape.cpp: the HTML rule and the two XML rules of the one escaping function.

#include <catch2/catch.hpp>
#include <string>

#include "report/escape.hpp"

using skelarm::report::escape;
using skelarm::report::Markup;

TEST_CASE("escape for HTML replaces the five markup characters", "[html][escape]") {
  CHECK(escape("<script>alert(1)</script>", Markup::html) ==
        "&lt;script&gt;alert(1)&lt;/script&gt;");
  CHECK(escape("a & b \"c\" 'd'", Markup::html) == "a &amp; b &quot;c&quot; &#39;d&#39;");
  // Escaping twice shows the text, not the character.
  CHECK(escape("&amp;", Markup::html) == "&amp;amp;");
  CHECK(escape("µ·τ ünïcode", Markup::html) == "µ·τ ünïcode");
}

TEST_CASE("escape for HTML passes other bytes through", "[html][escape]") {
  CHECK(escape("a\tb\nc\rd", Markup::html) == "a\tb\nc\rd");
  CHECK(escape("x\x01y\x80z", Markup::html) == "x\x01y\x80z");  // no UTF-8 check in HTML
}

TEST_CASE("escape for XML: references, attributes, characters XML 1.0 forbids", "[junit][escape]") {
  const std::string nasty = "a<script>&\"'b";
  CHECK(escape(nasty, Markup::xml_text) == "a&lt;script&gt;&amp;&quot;&apos;b");
  CHECK(escape(nasty, Markup::xml_attribute) == "a&lt;script&gt;&amp;&quot;&apos;b");
  CHECK(escape("a\tb\nc", Markup::xml_attribute) == "a&#9;b&#10;c");
  CHECK(escape("a\tb\nc", Markup::xml_text) == "a\tb\nc");
  CHECK(escape("a\rb", Markup::xml_text) == "a&#13;b");  // a literal CR is normalised away
  CHECK(escape("a\rb", Markup::xml_attribute) == "a&#13;b");
  // Not XML characters (a control byte, a lone continuation byte, an overlong '/'): U+FFFD.
  CHECK(escape("x\x01y\x80z\xC0\xAF", Markup::xml_text) == "x\uFFFDy\uFFFDz\uFFFD\uFFFD");
  CHECK(escape("°µ€😀", Markup::xml_text) == "°µ€😀");
  // A truncated sequence, a surrogate (ED A0 80) and U+FFFE are not characters either.
  CHECK(escape("a\xE2\x82", Markup::xml_text) == "a\uFFFD\uFFFD");
  CHECK(escape("\xED\xA0\x80", Markup::xml_text) == "\uFFFD\uFFFD\uFFFD");
  CHECK(escape("\xEF\xBF\xBE", Markup::xml_text) == "\uFFFD\uFFFD\uFFFD");
}
