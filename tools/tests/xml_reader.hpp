// A small, strict XML 1.0 reader for tests of the GPX and SVG writers: one root element, matching end
// tags, quoted and unique attributes, only the five predefined entities and numeric character
// references, an optional <?xml ...?> declaration and comments. Throws std::runtime_error with the byte
// offset at the first deviation. No DTDs, CDATA or namespaces processing (prefixes stay in the names).
#pragma once

#include <cctype>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace navgw::gw::test {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // entity references resolved
  std::vector<XmlElement> children;
  std::string text;  // character data directly inside, entity references resolved

  [[nodiscard]] bool has(std::string_view attribute) const {
    for (const auto& [k, v] : attributes)
      if (k == attribute) return true;
    return false;
  }
  [[nodiscard]] const std::string& attr(std::string_view attribute) const {
    for (const auto& [k, v] : attributes)
      if (k == attribute) return v;
    throw std::runtime_error("<" + name + "> has no attribute " + std::string(attribute));
  }
  // Every descendant (depth first, document order) with the given element name.
  [[nodiscard]] std::vector<const XmlElement*> find_all(std::string_view element) const {
    std::vector<const XmlElement*> out;
    const std::function<void(const XmlElement&)> walk = [&](const XmlElement& e) {
      for (const XmlElement& c : e.children) {
        if (c.name == element) out.push_back(&c);
        walk(c);
      }
    };
    walk(*this);
    return out;
  }
  // The first descendant whose attribute `id` equals `id`, or nullptr.
  [[nodiscard]] const XmlElement* find_id(std::string_view id) const {
    for (const XmlElement& c : children) {
      if (c.has("id") && c.attr("id") == id) return &c;
      if (const XmlElement* d = c.find_id(id)) return d;
    }
    return nullptr;
  }
};

class XmlParser {
 public:
  explicit XmlParser(std::string_view text) : text_(text) {}

  XmlElement parse() {
    if (text_.substr(0, 5) == "<?xml") {
      const std::size_t end = text_.find("?>");
      if (end == std::string_view::npos) fail("unterminated declaration");
      pos_ = end + 2;
    }
    misc();
    XmlElement root = element();
    misc();
    if (pos_ != text_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("XML offset " + std::to_string(pos_) + ": " + what);
  }
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_])) != 0)
      ++pos_;
  }
  void misc() {  // whitespace and comments
    for (;;) {
      space();
      if (text_.substr(pos_, 4) != "<!--") return;
      const std::size_t end = text_.find("-->", pos_ + 4);
      if (end == std::string_view::npos) fail("unterminated comment");
      pos_ = end + 3;
    }
  }
  std::string name() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[pos_])) != 0 || text_[pos_] == '_' ||
            text_[pos_] == ':' || text_[pos_] == '-' || text_[pos_] == '.'))
      ++pos_;
    if (pos_ == start) fail("name expected");
    return std::string(text_.substr(start, pos_ - start));
  }
  void reference(std::string& out) {
    const std::size_t end = text_.find(';', pos_);
    if (end == std::string_view::npos) fail("unterminated reference");
    const std::string_view ref = text_.substr(pos_ + 1, end - pos_ - 1);
    if (ref == "amp")
      out += '&';
    else if (ref == "lt")
      out += '<';
    else if (ref == "gt")
      out += '>';
    else if (ref == "quot")
      out += '"';
    else if (ref == "apos")
      out += '\'';
    else if (ref.size() > 1 && ref[0] == '#')
      out += '?';  // numeric reference: accepted, not decoded
    else
      fail("unknown entity &" + std::string(ref) + ";");
    pos_ = end + 1;
  }
  XmlElement element() {
    if (peek() != '<') fail("'<' expected");
    ++pos_;
    XmlElement e;
    e.name = name();
    for (;;) {
      space();
      if (peek() == '/' || peek() == '>') break;
      std::string key = name();
      space();
      if (peek() != '=') fail("'=' expected after attribute " + key);
      ++pos_;
      space();
      const char quote = peek();
      if (quote != '"' && quote != '\'') fail("quoted attribute value expected");
      ++pos_;
      std::string value;
      while (peek() != quote) {
        if (pos_ >= text_.size() || peek() == '<') fail("bad attribute value");
        if (peek() == '&') {
          reference(value);
        } else {
          value += text_[pos_++];
        }
      }
      ++pos_;
      if (e.has(key)) fail("duplicate attribute " + key);
      e.attributes.emplace_back(std::move(key), std::move(value));
    }
    if (peek() == '/') {
      ++pos_;
      if (peek() != '>') fail("'>' expected");
      ++pos_;
      return e;
    }
    ++pos_;  // '>'
    for (;;) {
      if (pos_ >= text_.size()) fail("unterminated element <" + e.name + ">");
      if (text_.substr(pos_, 4) == "<!--") {
        misc();
      } else if (text_.substr(pos_, 2) == "</") {
        pos_ += 2;
        if (name() != e.name) fail("mismatched end tag for <" + e.name + ">");
        space();
        if (peek() != '>') fail("'>' expected");
        ++pos_;
        return e;
      } else if (peek() == '<') {
        e.children.push_back(element());
      } else if (peek() == '&') {
        reference(e.text);
      } else {
        e.text += text_[pos_++];
      }
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

inline XmlElement parse_xml(std::string_view text) {
  return XmlParser(text).parse();
}

}  // namespace navgw::gw::test
