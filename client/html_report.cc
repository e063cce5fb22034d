#include "client/html_report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace posestream::client {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"};

}  // namespace

void HtmlReport::Paragraph(const std::string& text) {
  absl::StrAppend(&body_, "<p>", Escape(text), "</p>\n");
}

void HtmlReport::Table(
    const std::string& caption,
    const std::vector<std::pair<std::string, std::string>>& rows) {
  absl::StrAppend(&body_, "<table><caption>", Escape(caption), "</caption>\n");
  for (const auto& [k, v] : rows)
    absl::StrAppend(&body_, "<tr><th>", Escape(k), "</th><td>", Escape(v),
                    "</td></tr>\n");
  body_ += "</table>\n";
}

void HtmlReport::LinePlot(
    const std::string& caption, const std::string& y_label,
    const std::vector<double>& x,
    const std::vector<std::pair<std::string, std::vector<double>>>& series,
    double limit, const std::vector<std::string>& shade) {
  constexpr double kW = 860, kH = 260, kLeft = 60, kBottom = 30, kTop = 10,
                   kRight = 10;
  double x0 = x.empty() ? 0 : x.front(), x1 = x.empty() ? 1 : x.back(),
         y1 = std::max(limit, 1.0);
  for (const auto& s : series) {
    for (double v : s.second) {
      if (std::isfinite(v)) y1 = std::max(y1, v);
    }
  }
  if (x1 <= x0) x1 = x0 + 1;
  y1 *= 1.05;
  auto px = [&](double v) {
    return kLeft + (v - x0) / (x1 - x0) * (kW - kLeft - kRight);
  };
  auto py = [&](double v) {
    return kTop + (1 - v / y1) * (kH - kTop - kBottom);
  };
  std::string svg = absl::StrFormat(
      "<figure><svg width=\"%.0f\" height=\"%.0f\" "
      "xmlns=\"http://www.w3.org/2000/svg\">",
      kW, kH);
  absl::StrAppendFormat(&svg,
                        "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" "
                        "height=\"%.0f\" fill=\"#fafafa\" stroke=\"#999\"/>",
                        kLeft, kTop, kW - kLeft - kRight, kH - kTop - kBottom);
  // One band per shaded x, as wide as the step to the next x.
  for (std::size_t i = 0; i < x.size() && i < shade.size(); ++i) {
    if (shade[i].empty()) continue;
    const double next = i + 1 < x.size() ? x[i + 1] : x[i] + 1;
    absl::StrAppendFormat(&svg,
                          "<rect x=\"%.1f\" y=\"%.0f\" width=\"%.1f\" "
                          "height=\"%.0f\" fill=\"%s\" opacity=\"0.35\"/>",
                          px(x[i]), kTop, std::max(0.5, px(next) - px(x[i])),
                          kH - kTop - kBottom, Escape(shade[i]));
  }
  for (int t = 0; t <= 4; ++t) {
    const double v = y1 * t / 4;
    absl::StrAppendFormat(&svg,
                          "<text x=\"%.0f\" y=\"%.1f\" font-size=\"11\" "
                          "text-anchor=\"end\">%.0f</text>",
                          kLeft - 4, py(v) + 4, v);
  }
  absl::StrAppendFormat(&svg,
                        "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\">%s (x: "
                        "frame %.0f..%.0f)</text>",
                        kLeft, kH - 8, Escape(y_label), x0, x1);
  if (limit >= 0) {
    absl::StrAppendFormat(
        &svg,
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#888\" "
        "stroke-dasharray=\"4\"/>",
        px(x0), py(limit), px(x1), py(limit));
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    std::string points;
    for (std::size_t i = 0; i < x.size() && i < series[k].second.size(); ++i) {
      if (std::isfinite(series[k].second[i]))
        absl::StrAppendFormat(&points, "%.1f,%.1f ", px(x[i]),
                              py(series[k].second[i]));
    }
    absl::StrAppendFormat(&svg,
                          "<polyline fill=\"none\" stroke=\"%s\" "
                          "stroke-width=\"1.2\" points=\"%s\"/>",
                          kColours[k % 4], points);
    absl::StrAppendFormat(
        &svg,
        "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\" fill=\"%s\">%s</text>",
        kW - 200, kTop + 16 + 14 * k, kColours[k % 4], Escape(series[k].first));
  }
  absl::StrAppend(&svg, "</svg><figcaption>", Escape(caption),
                  "</figcaption></figure>\n");
  body_ += svg;
}

void HtmlReport::Image(const std::string& caption,
                       const std::string& jpeg_bytes) {
  absl::StrAppend(&body_, "<figure><img alt=\"", Escape(caption),
                  "\" src=\"data:image/jpeg;base64,",
                  absl::Base64Escape(jpeg_bytes), "\"/><figcaption>",
                  Escape(caption), "</figcaption></figure>\n");
}

std::string HtmlReport::Html() const {
  return absl::StrCat(
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>",
      Escape(title_),
      "</title><style>body{font-family:sans-serif;margin:2em;max-width:900px}"
      "table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid "
      "#ccc;padding:3px 8px;text-align:left}"
      "caption{font-weight:bold;text-align:left}figure{display:inline-block;"
      "margin:0.5em}"
      "figcaption{font-size:12px;color:#555}</style></head><body><h1>",
      Escape(title_), "</h1>\n", body_, "</body></html>\n");
}

}  // namespace posestream::client
