#include "input.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "ommpc/errors.hpp"

namespace ommpc::detail {

std::string quote(std::string_view text, std::size_t maxChars, char mark) {
  std::string out;
  if (mark) out += mark;
  const std::size_t n = std::min(text.size(), maxChars);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    switch (c) {
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\\':
        out += "\\\\";
        break;
      default:
        if (c == static_cast<unsigned char>(mark) && mark) {
          out += '\\';
          out += mark;
          break;
        }
        if (c < 0x20 || c >= 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  if (mark) out += mark;
  if (text.size() > n) out += "… (" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::string readInputFile(const std::string& path, const std::string& where,
                          std::uintmax_t maxBytes, const char* limitName,
                          const std::function<std::string(const std::string&)>& cannotOpen) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    throw ConfigError(cannotOpen(ec ? ec.message() : std::string("No such file or directory")));
  }
  if (!fs::is_regular_file(st)) {
    const char* kind = fs::is_directory(st)                                 ? "a directory"
                       : fs::is_fifo(st)                                    ? "a FIFO (named pipe)"
                       : fs::is_socket(st)                                  ? "a socket"
                       : fs::is_block_file(st) || fs::is_character_file(st) ? "a device"
                                                                            : "not a regular file";
    throw ConfigError(where + ": cannot read: is " + std::string(kind) +
                      "; give the path of a regular file");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > maxBytes) {
    throw ConfigError(where + ": the file has " + std::to_string(size) +
                      " bytes, more than the limit of " + std::to_string(maxBytes) + " (" +
                      limitName + "; raise it to read larger files)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ConfigError(cannotOpen(err ? std::string(std::strerror(err)) : "unknown error"));
  }
  std::string data;
  if (!ec) data.reserve(static_cast<std::size_t>(size));
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    data.append(buf, static_cast<std::size_t>(in.gcount()));
    if (data.size() > maxBytes) {  // the file grew while being read
      throw ConfigError(where + ": the file has more than " + std::to_string(maxBytes) +
                        " bytes (" + limitName + "; raise it to read larger files)");
    }
  }
  if (in.bad()) throw ConfigError(where + ": read error");
  return data;
}

LineSplitter::LineSplitter(std::string_view text) : text_(text) {
  if (hasBom(text_)) pos_ = 3;
}

bool LineSplitter::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t end = text_.find_first_of("\r\n", pos_);
  ++line_;
  if (end == std::string_view::npos) {
    line = text_.substr(pos_);
    pos_ = text_.size();
    return true;
  }
  line = text_.substr(pos_, end - pos_);
  pos_ = end + 1;
  if (text_[end] == '\r' && pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
  return true;
}

}  // namespace ommpc::detail
