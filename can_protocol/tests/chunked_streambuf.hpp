// Test support: a stream buffer that hands out a text `chunk` bytes per underflow and reports nothing
// buffered beforehand, as a pipe does, so that a reader must assemble lines across arbitrary boundaries.
#pragma once

#include <algorithm>
#include <cstddef>
#include <streambuf>
#include <string>
#include <utility>

namespace navgw::can::testing {

class ChunkedStreambuf : public std::streambuf {
 public:
  ChunkedStreambuf(std::string text, std::size_t chunk)
      : text_(std::move(text)), chunk_(std::max<std::size_t>(chunk, 1)) {}

 protected:
  int_type underflow() override {
    if (pos_ >= text_.size()) return traits_type::eof();
    const std::size_t n = std::min(chunk_, text_.size() - pos_);
    char* p = text_.data() + pos_;
    setg(p, p, p + n);
    pos_ += n;
    return traits_type::to_int_type(*p);
  }

 private:
  std::string text_;
  std::size_t chunk_;
  std::size_t pos_ = 0;
};

}  // namespace navgw::can::testing
