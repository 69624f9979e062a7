#include "backend/servo_model.hpp"
