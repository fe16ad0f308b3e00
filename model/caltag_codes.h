// The CALTag marker code (docs/caltag.md, after the original authors'
// generator): a 16-bit codeword = (ID << 6) | CRC6(ID) laid out as the 4 x 4
// central cells of a marker, bit 15 at the top-left cell of the upright
// marker, row by row, down to bit 0 at the bottom-right; bit 1 = white.
#ifndef OMMA_MODEL_CALTAG_CODES_H_
#define OMMA_MODEL_CALTAG_CODES_H_

#include <cstdint>
#include <vector>

namespace omma {

// Remainder of ID * 2^6 divided by x^6 + x + 1 (0x43) over GF(2): no
// initial value, no reflection, no final xor.
uint16_t CaltagCrc6(uint16_t id);
uint16_t CaltagCodeword(uint16_t id);  // (id << 6) | CaltagCrc6(id)

// The 4 x 4 bit grid turned 90 degrees counter-clockwise.
uint16_t RotateCode90(uint16_t code);
int HammingDistance(uint16_t a, uint16_t b);

// The usable codes in order: the codewords of IDs 0..1023 with 4..12 one
// bits, then, walking the list, each kept code's 90, 180 and 270 degree
// rotations remove every code (itself included) within Hamming distance < 2
// of one of them. 692 codes; boards use them in row-major order from the
// bottom row.
const std::vector<uint16_t>& CaltagCodeTable();

}  // namespace omma

#endif  // OMMA_MODEL_CALTAG_CODES_H_
