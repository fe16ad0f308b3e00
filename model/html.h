// The pieces of omma's self-contained HTML pages (the inspect report, the
// capture sheet): escaping, numbers, tables, images and the page around
// them. Everything here returns markup; text that comes from data (file
// names, labels, messages) enters it through HtmlEscape only.
#ifndef OMMA_MODEL_HTML_H_
#define OMMA_MODEL_HTML_H_

#include <string>
#include <utility>
#include <vector>

namespace omma {

// `text` as HTML character data or a quoted attribute value: & < > " and '
// become entities, everything else (UTF-8 included) stays.
std::string HtmlEscape(const std::string& text);

// `value` printed by `format`, a printf format with one double conversion
// ("%.3f", "%g m"); the caller passes a literal.
std::string FormatDouble(const char* format, double value);

// FormatDouble for a page: "&ndash;" where `value` is not finite.
std::string HtmlNumber(double value, const char* format = "%.3f");

// <img src=... alt=...>, both escaped.
std::string HtmlImage(const std::string& src, const std::string& alt);

// One cell of an HtmlTable: its markup and the CSS classes of its <td>
// ("l": left-aligned, as HtmlPage's style has it).
struct HtmlCell {
  // Implicit: most cells are markup alone.
  HtmlCell(std::string markup, std::string css_class = "")  // NOLINT
      : html(std::move(markup)), css(std::move(css_class)) {}
  HtmlCell(const char* markup)  // NOLINT
      : html(markup) {}
  std::string html;
  std::string css;
};

// A <table>: one header row, then rows of cells. Header and cells are
// markup (HtmlEscape what comes from data); the row id is escaped.
class HtmlTable {
 public:
  explicit HtmlTable(const std::vector<std::string>& header);
  // Appends a row; `id`, when not empty, becomes the row's id attribute.
  void AddRow(const std::vector<HtmlCell>& cells, const std::string& id = "");
  std::string Markup() const;

 private:
  std::string rows_;
};

// A whole self-contained page: the doctype, a head with the escaped
// `title` and a style (sans-serif text; tables with collapsed 1 px grey
// borders, right-aligned cells, grey header cells; td.l left-aligned)
// followed by `style`, then `body` (markup) and, when not empty,
// `script` in a <script> element at the body's end.
std::string HtmlPage(const std::string& title, const std::string& style,
                     const std::string& body, const std::string& script = "");

}  // namespace omma

#endif  // OMMA_MODEL_HTML_H_
