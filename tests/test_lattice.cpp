#include <gtest/gtest.h>
#include "cellsat/lattice.hpp"
TEST(Lattice, placeholder) { EXPECT_EQ(cellsat::Rotation::all().size(), 24u); }
