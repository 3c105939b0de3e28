#include "cellsat/verify.hpp"
