#ifndef POSESTREAM_CLIENT_HTML_REPORT_H_
#define POSESTREAM_CLIENT_HTML_REPORT_H_

#include <string>
#include <utility>
#include <vector>

namespace posestream::client {

// One self-contained HTML page (no external files): summary tables, line plots
// as inline SVG, and images embedded as data URIs.
class HtmlReport {
 public:
  explicit HtmlReport(std::string title) : title_(std::move(title)) {}
  void Paragraph(const std::string& text);
  void Table(const std::string& caption,
             const std::vector<std::pair<std::string, std::string>>& rows);
  // One or more series over x; `limit` draws a dashed horizontal line (ignored
  // if < 0); `shade`, when given, a background colour per x (an SVG colour,
  // or empty for none), e.g. the frames a track was lost.
  void LinePlot(
      const std::string& caption, const std::string& y_label,
      const std::vector<double>& x,
      const std::vector<std::pair<std::string, std::vector<double>>>& series,
      double limit = -1, const std::vector<std::string>& shade = {});
  void Image(const std::string& caption, const std::string& jpeg_bytes);
  std::string Html() const;

 private:
  std::string title_;
  std::string body_;
};

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_HTML_REPORT_H_
