#include "ehs/rt/backstepping.hpp"

#include <cmath>

namespace ehs::rt {

}  // namespace ehs::rt
