// config::Writer: nested maps of scalars and vectors written as block YAML. No YAML library:
// the output is a small, fixed subset (plain or double-quoted scalars, flow sequences).
#include <cctype>
#include <charconv>
#include <cmath>
#include <ostream>
#include <sstream>
#include <string_view>

#include "ommpc/config/reader.hpp"

namespace ommpc::config {

struct Writer::Impl {
  struct Entry {
    std::string key;
    std::string text;               // the formatted scalar or flow sequence (leaf entries)
    std::unique_ptr<Writer> child;  // sub-map (non-null for map entries)
  };
  std::vector<Entry> entries;

  Entry& entry(const std::string& key) {
    for (Entry& e : entries) {
      if (e.key == key) return e;
    }
    entries.push_back(Entry{key, std::string(), nullptr});
    return entries.back();
  }
  void setText(const std::string& key, std::string text) {
    Entry& e = entry(key);
    e.child.reset();
    e.text = std::move(text);
  }
};

namespace {

bool isReserved(std::string_view s) {
  static const char* const kWords[] = {"true", "false", "yes", "no", "on",   "off",
                                       "null", "y",     "n",   "~",  ".inf", ".nan"};
  std::string lower(s);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* w : kWords) {
    if (lower == w) return true;
  }
  return false;
}

// A plain (unquoted) scalar is safe if it starts with a letter or '_' and contains only
// letters, digits and _ - . / ; everything else is double-quoted.
bool plainSafe(std::string_view s) {
  if (s.empty() || isReserved(s)) return false;
  const unsigned char c0 = static_cast<unsigned char>(s[0]);
  if (!(std::isalpha(c0) || c0 == '_')) return false;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '/')) return false;
  }
  return true;
}

std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          static const char* const kHex = "0123456789abcdef";
          out += "\\x";
          out += kHex[c >> 4];
          out += kHex[c & 15];
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string scalarText(std::string_view s) {
  return plainSafe(s) ? std::string(s) : quoted(s);
}

template <class V>
std::string sequenceText(const V& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) out += ", ";
    out += Writer::formatDouble(v[i]);
  }
  return out + "]";
}

}  // namespace

std::string Writer::formatDouble(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  std::string s(buf, r.ptr);
  const std::size_t e = s.find('e');
  if (s.find('.') == std::string::npos) {
    // YAML 1.1 floats need a '.'; an exponent also needs a sign (to_chars always writes one).
    if (e == std::string::npos) {
      s += ".0";
    } else {
      s.insert(e, ".0");
    }
  }
  return s;
}

Writer::Writer() : impl_(std::make_unique<Impl>()) {}
Writer::~Writer() = default;
Writer::Writer(Writer&&) noexcept = default;
Writer& Writer::operator=(Writer&&) noexcept = default;

Writer& Writer::child(const std::string& key) {
  Impl::Entry& e = impl_->entry(key);
  if (!e.child) {
    e.child = std::make_unique<Writer>();
    e.text.clear();
  }
  return *e.child;
}

Writer& Writer::set(const std::string& key, double value) {
  impl_->setText(key, formatDouble(value));
  return *this;
}
Writer& Writer::set(const std::string& key, int value) {
  impl_->setText(key, std::to_string(value));
  return *this;
}
Writer& Writer::set(const std::string& key, std::uint64_t value) {
  impl_->setText(key, std::to_string(value));
  return *this;
}
Writer& Writer::set(const std::string& key, bool value) {
  impl_->setText(key, value ? "true" : "false");
  return *this;
}
Writer& Writer::set(const std::string& key, const std::string& value) {
  impl_->setText(key, scalarText(value));
  return *this;
}
Writer& Writer::set(const std::string& key, const char* value) {
  return set(key, std::string(value ? value : ""));
}
Writer& Writer::set(const std::string& key, const Eigen::Vector3d& value) {
  impl_->setText(key, sequenceText(value));
  return *this;
}
Writer& Writer::set(const std::string& key, const Eigen::VectorXd& value) {
  impl_->setText(key, sequenceText(value));
  return *this;
}

void Writer::writeBody(std::ostream& os, int indent) const {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  for (const auto& e : impl_->entries) {
    os << pad << scalarText(e.key) << ":";
    if (e.child) {
      if (e.child->impl_->entries.empty()) {
        os << " {}\n";
      } else {
        os << "\n";
        e.child->writeBody(os, indent + 2);
      }
    } else {
      os << " " << e.text << "\n";
    }
  }
}

void Writer::write(std::ostream& os, const std::string& header) const {
  if (!header.empty()) {
    std::istringstream lines(header);
    std::string line;
    while (std::getline(lines, line)) os << "#" << (line.empty() ? "" : " ") << line << "\n";
  }
  if (impl_->entries.empty()) {
    os << "{}\n";
    return;
  }
  writeBody(os, 0);
}

std::string Writer::str(const std::string& header) const {
  std::ostringstream os;
  write(os, header);
  return os.str();
}

}  // namespace ommpc::config
