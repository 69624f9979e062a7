#include "rotrax/math/rotation.hpp"
