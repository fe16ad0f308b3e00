#include "model/caltag_codes.h"

#include <bitset>

namespace omma {

uint16_t CaltagCrc6(uint16_t id) {
  constexpr uint32_t kPolynomial = 0x43;  // x^6 + x + 1
  uint32_t remainder = static_cast<uint32_t>(id) << 6;
  for (int bit = 15; bit >= 6; --bit) {
    if (remainder & (1u << bit)) remainder ^= kPolynomial << (bit - 6);
  }
  return static_cast<uint16_t>(remainder & 0x3f);
}

uint16_t CaltagCodeword(uint16_t id) {
  return static_cast<uint16_t>((id << 6) | CaltagCrc6(id));
}

uint16_t RotateCode90(uint16_t code) {
  // Cell (row, col) holds bit 15 - (4 row + col). A counter-clockwise turn
  // moves cell (row, col) to (3 - col, row).
  uint16_t rotated = 0;
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      if (code & (1u << (15 - (4 * row + col)))) {
        const int new_row = 3 - col;
        const int new_col = row;
        rotated |= static_cast<uint16_t>(1u << (15 - (4 * new_row + new_col)));
      }
    }
  }
  return rotated;
}

int HammingDistance(uint16_t a, uint16_t b) {
  return static_cast<int>(std::bitset<16>(a ^ b).count());
}

namespace {

std::vector<uint16_t> BuildCodeTable() {
  std::vector<uint16_t> kept;
  for (uint16_t id = 0; id < 1024; ++id) {
    const uint16_t code = CaltagCodeword(id);
    const int ones = static_cast<int>(std::bitset<16>(code).count());
    if (ones >= 4 && ones <= 12) kept.push_back(code);
  }
  std::vector<bool> alive(kept.size(), true);
  for (size_t i = 0; i < kept.size(); ++i) {
    if (!alive[i]) continue;
    uint16_t rotations[3];
    rotations[0] = RotateCode90(kept[i]);
    rotations[1] = RotateCode90(rotations[0]);
    rotations[2] = RotateCode90(rotations[1]);
    for (size_t j = 0; j < kept.size(); ++j) {
      if (!alive[j]) continue;
      for (uint16_t rotation : rotations) {
        if (HammingDistance(kept[j], rotation) < 2) {
          alive[j] = false;
          break;
        }
      }
    }
  }
  std::vector<uint16_t> table;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (alive[i]) table.push_back(kept[i]);
  }
  return table;
}

}  // namespace

const std::vector<uint16_t>& CaltagCodeTable() {
  static const std::vector<uint16_t> table = BuildCodeTable();
  return table;
}

}  // namespace omma
