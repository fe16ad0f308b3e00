#include "model/html.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace omma {
namespace {

// A label from data that would run a script, close an attribute or start
// an entity if it went into a page as it is.
const char kHostile[] = "<script>alert('x')</script> \"Tom & Jerry\"";
const char kHostileEscaped[] =
    "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &quot;Tom &amp; "
    "Jerry&quot;";

TEST(HtmlTest, EscapeTurnsMarkupCharactersIntoEntities) {
  EXPECT_EQ(HtmlEscape(kHostile), kHostileEscaped);
  // Entities are escaped again: the text reads as written.
  EXPECT_EQ(HtmlEscape("&lt;"), "&amp;lt;");
  // Everything else, UTF-8 included, is left as it is.
  EXPECT_EQ(HtmlEscape("eye 3: \xcf\x83 = 0.25 px"),
            "eye 3: \xcf\x83 = 0.25 px");
}

TEST(HtmlTest, NumbersAreFormattedAndMissingOnesAreADash) {
  EXPECT_EQ(HtmlNumber(1.23456), "1.235");
  EXPECT_EQ(HtmlNumber(42.0, "%.0f %%"), "42 %");
  EXPECT_EQ(HtmlNumber(std::nan("")), "&ndash;");
  EXPECT_EQ(HtmlNumber(std::numeric_limits<double>::infinity()), "&ndash;");
  EXPECT_EQ(FormatDouble("%g m", 3.2), "3.2 m");
}

TEST(HtmlTest, ImagesEscapeTheirSourceAndText) {
  EXPECT_EQ(HtmlImage("figures/a&b.png", kHostile),
            std::string("<img src=\"figures/a&amp;b.png\" alt=\"") +
                kHostileEscaped + "\">");
}

TEST(HtmlTest, TablesHaveTheirHeaderRowsIdsAndClasses) {
  HtmlTable table({"eye", "RMS px"});
  table.AddRow({"1", HtmlCell(HtmlEscape("a<b"), "l")}, "eye-1");
  table.AddRow({"2", HtmlNumber(std::nan(""))});
  EXPECT_EQ(table.Markup(),
            "<table><tr><th>eye</th><th>RMS px</th></tr>\n"
            "<tr id=\"eye-1\"><td>1</td><td class=\"l\">a&lt;b</td></tr>\n"
            "<tr><td>2</td><td>&ndash;</td></tr>\n</table>\n");
  HtmlTable hostile({"x"});
  hostile.AddRow({"1"}, kHostile);
  EXPECT_NE(hostile.Markup().find(kHostileEscaped), std::string::npos);
  EXPECT_EQ(hostile.Markup().find("<script>"), std::string::npos);
}

TEST(HtmlTest, APageHasItsEscapedTitleItsBodyAndItsScriptLast) {
  const std::string page =
      HtmlPage(kHostile, "img{margin:4px}", "<p>body</p>\n", "var x = 1;\n");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_NE(page.find(std::string("<title>") + kHostileEscaped + "</title>"),
            std::string::npos);
  // The only script is the page's own.
  EXPECT_EQ(page.find("<script>"), page.rfind("<script>"));
  EXPECT_LT(page.find("img{margin:4px}"), page.find("</style>"));
  EXPECT_LT(page.find("<p>body</p>"), page.find("<script>\nvar x = 1;"));
  const std::string end = "</script>\n</body></html>\n";
  EXPECT_EQ(page.substr(page.size() - end.size()), end);
  EXPECT_EQ(HtmlPage("t", "", "").find("<script>"), std::string::npos);
}

}  // namespace
}  // namespace omma
