// The offline tools' error: a problem with what the user gave them (a file's content, with
// "file:line[:column]: " first, or an argument, named as on the command line), reported by the CLI as
// "navgw: error: <message>" with exit status 1.
#pragma once

#include <stdexcept>

namespace navgw::gw {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace navgw::gw
