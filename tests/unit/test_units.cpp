#include <gtest/gtest.h>

#include "pdlee/core/units.hpp"

using namespace pdlee;

TEST(Units, ParsesQuantitiesToSI) {
  std::string why;
  EXPECT_DOUBLE_EQ(parse_quantity("2 mm", &why)->value, 2e-3);
  EXPECT_DOUBLE_EQ(parse_quantity("70 m/s", &why)->value, 70.0);
  EXPECT_DOUBLE_EQ(parse_quantity("7 GPa", &why)->value, 7e9);
  EXPECT_DOUBLE_EQ(parse_quantity("400 us", &why)->value, 400e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("150 J/m^2", &why)->value, 150.0);
  EXPECT_DOUBLE_EQ(parse_quantity("1.4 g/cm^3", &why)->value, 1400.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2540 kg/m3", &why)->value, 2540.0);
  EXPECT_TRUE(parse_quantity("2540 kg/m3", &why)->dimension == dim::density);
  EXPECT_TRUE(parse_quantity("150 J/m^2", &why)->dimension == dim::fracture_energy);
  EXPECT_TRUE(parse_quantity("1.6863e22 N/m^6", &why)->dimension == dim::micromodulus);
  EXPECT_TRUE(parse_quantity("45 deg", &why)->dimension == dim::angle);
  EXPECT_TRUE(parse_quantity("1e-8", &why)->dimension == dim::none);
}

TEST(Units, RejectsBadText) {
  std::string why;
  EXPECT_FALSE(parse_quantity("fast", &why));
  EXPECT_FALSE(parse_quantity("2 furlongs", &why));
  EXPECT_NE(why.find("furlongs"), std::string::npos);
  EXPECT_FALSE(parse_quantity("2 m/s/s", &why));
  EXPECT_FALSE(parse_quantity("2 m/", &why));
  // an exponent beyond +-12 (the fuzzer's first finding: J^1303332880 overflowed the dimension)
  EXPECT_FALSE(parse_quantity("0 J0000000000000000001303332880", &why));
  EXPECT_NE(why.find("beyond"), std::string::npos) << why;
  EXPECT_TRUE(parse_quantity("1 m^12", &why));
}
