// Database (dbc.hpp) -> DBC text.
//
// The output follows Vector's statement order (VERSION, NS_, BS_, BU_, VAL_TABLE_, BO_/SG_, BO_TX_BU_,
// EV_, ENVVAR_DATA_, CM_, BA_DEF_, BA_DEF_REL_, BA_DEF_DEF_, BA_DEF_DEF_REL_, BA_, BA_REL_, VAL_,
// SIG_GROUP_, SIG_VALTYPE_, SG_MUL_VAL_) with LF line ends. Numbers are written in the shortest form that
// reads back to the same double (std::to_chars), BA_ lines only for explicit (non-default) attribute
// values, and SG_MUL_VAL_ only for multiplexed signals that the simple `mN` form cannot express; so
// parse_dbc(write_dbc(db)) yields a Database equal to db.
#pragma once

#include <string>

#include "navgw/can/dbc.hpp"

namespace navgw::can {

[[nodiscard]] std::string write_dbc(const Database& database);

}  // namespace navgw::can
