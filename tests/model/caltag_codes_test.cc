#include "model/caltag_codes.h"

#include <gtest/gtest.h>

#include <bitset>
#include <cstdint>
#include <set>
#include <vector>

namespace omma {
namespace {

// Minimum Hamming distance the table guarantees between any code and any
// other code or any rotation of any code (docs/caltag.md).
constexpr int kMinimumDistance = 2;

// Remainder of a 16-bit polynomial divided by x^6 + x + 1, written from the
// definition independently of CaltagCrc6.
uint32_t RemainderMod0x43(uint32_t value) {
  for (int bit = 31; bit >= 6; --bit) {
    if (value & (1u << bit)) value ^= 0x43u << (bit - 6);
  }
  return value;
}

TEST(CaltagCodesTest, TableMatchesTheOriginalGenerator) {
  const std::vector<uint16_t>& table = CaltagCodeTable();
  ASSERT_EQ(table.size(), 692u);
  const std::vector<uint16_t> first = {197, 335, 394, 457, 603, 670,
                                       733, 788, 855, 914, 977, 1139};
  EXPECT_EQ(std::vector<uint16_t>(table.begin(), table.begin() + 12), first);
  EXPECT_EQ(table[329], 25047);  // the 330th: the last one of the A0 board
  // The first IDs: 3, 5, 6, 7, 9, 10.
  const uint16_t ids[] = {3, 5, 6, 7, 9, 10};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(table[i] >> 6, ids[i]);
}

TEST(CaltagCodesTest, FirstThirtyTwoMatchTheRealPhotograph) {
  // shared/data/caltag-real/README.md: the board in test1.png, rows from
  // the bottom, row-major.
  const std::vector<uint16_t> photograph = {
      197,  335,  394,  457,  603,  670,  733,  788,  855,  914,  977,
      1139, 1206, 1269, 1340, 1407, 1466, 1529, 1576, 1643, 1710, 1773,
      1828, 1895, 1954, 2017, 2083, 2213, 2278, 2351, 2412, 2473};
  const std::vector<uint16_t>& table = CaltagCodeTable();
  ASSERT_GE(table.size(), 32u);
  EXPECT_EQ(std::vector<uint16_t>(table.begin(), table.begin() + 32),
            photograph);
}

TEST(CaltagCodesTest, Crc6IsTheRemainderByXSixPlusXPlusOne) {
  EXPECT_EQ(CaltagCrc6(0), 0);
  EXPECT_EQ(CaltagCrc6(1), 3);  // x^6 = x + 1 (mod x^6 + x + 1)
  EXPECT_EQ(CaltagCrc6(2), 6);  // x^7 = x^2 + x
  EXPECT_EQ(CaltagCrc6(3), 5);
  EXPECT_EQ(CaltagCodeword(3), 197);
  EXPECT_EQ(CaltagCodeword(5), 335);
  for (uint32_t id = 0; id < 1024; ++id) {
    const uint16_t code = CaltagCodeword(static_cast<uint16_t>(id));
    EXPECT_EQ(code >> 6, id);
    EXPECT_LT(CaltagCrc6(static_cast<uint16_t>(id)), 64);
    // A codeword is a multiple of the generator polynomial.
    EXPECT_EQ(RemainderMod0x43(code), 0u) << "id " << id;
    // No initial value and no final xor: the CRC is linear in the ID.
    uint16_t crc_of_bits = 0;
    for (int bit = 0; bit < 10; ++bit) {
      if (id & (1u << bit)) crc_of_bits ^= CaltagCrc6(1u << bit);
    }
    EXPECT_EQ(CaltagCrc6(static_cast<uint16_t>(id)), crc_of_bits);
  }
}

TEST(CaltagCodesTest, RotateCode90TurnsTheGridCounterClockwise) {
  // Cell (row, col) is bit 15 - (4 row + col); a counter-clockwise turn
  // carries the top-left cell to the bottom-left and the top-right cell to
  // the top-left.
  EXPECT_EQ(RotateCode90(1u << 15), 1u << 3);
  EXPECT_EQ(RotateCode90(1u << 12), 1u << 15);
  EXPECT_EQ(RotateCode90(1u << 0), 1u << 12);  // bottom-right -> top-right
  // The top row becomes the left column.
  EXPECT_EQ(RotateCode90(0xF000), 0x8888);
  for (uint32_t code = 0; code < 65536; ++code) {
    const uint16_t c = static_cast<uint16_t>(code);
    const uint16_t turned = RotateCode90(c);
    ASSERT_EQ(std::bitset<16>(turned).count(), std::bitset<16>(c).count());
    ASSERT_EQ(RotateCode90(RotateCode90(RotateCode90(turned))), c)
        << "code " << code;
  }
}

TEST(CaltagCodesTest, HammingDistanceCountsDifferingBits) {
  EXPECT_EQ(HammingDistance(0, 0), 0);
  EXPECT_EQ(HammingDistance(0xFFFF, 0), 16);
  EXPECT_EQ(HammingDistance(0b1010, 0b0110), 2);
}

TEST(CaltagCodesTest, CodesAndRotationsAreWellSeparated) {
  const std::vector<uint16_t>& table = CaltagCodeTable();
  EXPECT_EQ(std::set<uint16_t>(table.begin(), table.end()).size(),
            table.size());
  EXPECT_TRUE(std::is_sorted(table.begin(), table.end()));
  int closest = 16;
  for (uint16_t a : table) {
    const int ones = static_cast<int>(std::bitset<16>(a).count());
    EXPECT_GE(ones, 4);
    EXPECT_LE(ones, 12);
    uint16_t rotation = a;
    for (int turn = 0; turn < 4; ++turn) {
      for (uint16_t b : table) {
        if (turn == 0 && a == b) continue;
        closest = std::min(closest, HammingDistance(rotation, b));
      }
      rotation = RotateCode90(rotation);
    }
  }
  EXPECT_GE(closest, kMinimumDistance);
}

TEST(CaltagCodesTest, TableIsBuiltOnce) {
  EXPECT_EQ(&CaltagCodeTable(), &CaltagCodeTable());
}

}  // namespace
}  // namespace omma
