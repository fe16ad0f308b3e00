#include "model/html.h"

#include <cmath>
#include <cstdio>

namespace omma {
namespace {

// What every page shares; a page's own style follows it and may override.
constexpr char kBaseStyle[] =
    "body{font-family:sans-serif}"
    "table{border-collapse:collapse}"
    "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
    "th{background:#eee}td.l{text-align:left}";

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string FormatDouble(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

std::string HtmlNumber(double value, const char* format) {
  return std::isfinite(value) ? FormatDouble(format, value) : "&ndash;";
}

std::string HtmlImage(const std::string& src, const std::string& alt) {
  return "<img src=\"" + HtmlEscape(src) + "\" alt=\"" + HtmlEscape(alt) +
         "\">";
}

HtmlTable::HtmlTable(const std::vector<std::string>& header) {
  rows_ = "<tr>";
  for (const std::string& h : header) rows_ += "<th>" + h + "</th>";
  rows_ += "</tr>\n";
}

void HtmlTable::AddRow(const std::vector<HtmlCell>& cells,
                       const std::string& id) {
  rows_ += id.empty() ? "<tr>" : "<tr id=\"" + HtmlEscape(id) + "\">";
  for (const HtmlCell& cell : cells) {
    rows_ += cell.css.empty() ? "<td>"
                              : "<td class=\"" + HtmlEscape(cell.css) + "\">";
    rows_ += cell.html + "</td>";
  }
  rows_ += "</tr>\n";
}

std::string HtmlTable::Markup() const {
  return "<table>" + rows_ + "</table>\n";
}

std::string HtmlPage(const std::string& title, const std::string& style,
                     const std::string& body, const std::string& script) {
  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<title>" +
      HtmlEscape(title) + "</title><style>" + kBaseStyle + style +
      "</style></head><body>\n" + body;
  if (!script.empty()) page += "<script>\n" + script + "</script>\n";
  return page + "</body></html>\n";
}

}  // namespace omma
