// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/backstepping.hpp"

#include <cmath>

namespace ehs::rt {

}  // namespace ehs::rt
