// The page around the data: decimation, escaping, the HTML with the embedded viewer.
#include "replay.hpp"

#include <cmath>

#include "bundle.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::app::replay {

bool bundleAvailable() {
  return kBundleChunkCount > 0;
}

void requireBundle() {
  if (!bundleAvailable())
    throw Error(
        "--replay: this ommpc was built without the 3-D replay viewer (its script is bundled "
        "from web/ with node and the npm packages in web/node_modules): run scripts/setup.sh "
        "(it installs nodejs and npm, then runs npm ci in web/), then cmake and build again");
}

std::vector<std::size_t> frameIndices(std::size_t rows, std::size_t maxFrames) {
  std::vector<std::size_t> idx;
  if (rows == 0) return idx;
  if (maxFrames < 2) maxFrames = 2;
  if (rows <= maxFrames) {
    idx.resize(rows);
    for (std::size_t i = 0; i < rows; ++i) idx[i] = i;
    return idx;
  }
  idx.resize(maxFrames);
  const double step = static_cast<double>(rows - 1) / static_cast<double>(maxFrames - 1);
  for (std::size_t k = 0; k < maxFrames; ++k)
    idx[k] = static_cast<std::size_t>(std::llround(static_cast<double>(k) * step));
  idx.back() = rows - 1;
  return idx;
}

std::string scriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size() + 16);
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (c == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      out += "<\\";  // "</" -> "<\/": the same JSON string, cannot end the script element
    } else if (c == '<' && json.compare(i, 4, "<!--") == 0) {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string htmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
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
      default:
        out += c;
    }
  }
  return out;
}

std::string page(const std::string& title, const std::string& dataJson) {
  requireBundle();
  std::string html;
  std::size_t size = dataJson.size() + 2048;
  for (std::size_t i = 0; i < kBundleChunkCount; ++i)
    size += std::char_traits<char>::length(kBundleChunks[i]);
  html.reserve(size);
  html +=
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<!-- The 3-D replay of an ommpc run (docs/replay.md). Self-contained: the viewer "
      "(web/src/replay.js) and three.js (MIT licence, notice at the end of the script) are "
      "bundled below; the run's data is the JSON in #ommpc-data. -->\n<title>";
  html += htmlEscape(title);
  html +=
      " - ommpc replay</title>\n</head>\n<body>\n<script type=\"application/json\" "
      "id=\"ommpc-data\">";
  html += scriptSafe(dataJson);
  html += "</script>\n<script>\n";
  for (std::size_t i = 0; i < kBundleChunkCount; ++i) html += kBundleChunks[i];
  html += "\n</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace ommpc::app::replay
