#pragma once
// The cube-map direction layout of docs/design.md §4 and a bitmap over it. This is a contract:
// reports, images and every discrete backend use exactly this layout.
//
// Face order +X, -X, +Y, -Y, +Z, -Z. In a face, column <-> s, row <-> t, pixel centres at
// ((c + 1/2) / N, (r + 1/2) / N); with sc = 2s - 1, tc = 2t - 1 the unnormalized direction is
// +X:(1,-tc,-sc) -X:(-1,-tc,sc) +Y:(sc,1,tc) -Y:(sc,-1,-tc) +Z:(sc,-tc,1) -Z:(-sc,-tc,-1).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/Types.h"

namespace vantage::cubemap {

inline constexpr int kFaces = 6;
inline constexpr int kMinResolution = 1;
inline constexpr int kMaxResolution = 1024;

/// The face's frame: direction(sc, tc) = axis + sc * sAxis + tc * tAxis.
struct FaceFrame {
  Vec3 axis;
  Vec3 sAxis;
  Vec3 tAxis;
};
const FaceFrame& faceFrame(int face);
const char* faceName(int face);

/// Unnormalized direction through face coordinates sc, tc in [-1, 1].
Vec3 faceDirection(int face, double sc, double tc);
/// Unit direction through the centre of pixel (row, col) of a face of an N x N map.
Vec3 pixelCenter(int face, int row, int col, int n);
/// Unnormalized direction through corner k (0..3: bit 0 the next column, bit 1 the next row) of
/// pixel (row, col) of a face of an N x N map.
Vec3 pixelCorner(int face, int row, int col, int k, int n);

struct Pixel {
  int face = 0;
  int row = 0;
  int col = 0;
};
/// The pixel whose solid angle contains the direction (ties go to the lower face index).
Pixel locate(const Vec3& direction, int n);
/// Face and face coordinates (sc, tc) of a direction.
int project(const Vec3& direction, double& sc, double& tc);

/// Exact solid angle of pixel (row, col) of an N x N face (same for every face).
double pixelSolidAngle(int row, int col, int n);

inline std::size_t bitIndex(int face, int row, int col, int n) {
  return (static_cast<std::size_t>(face) * static_cast<std::size_t>(n) + static_cast<std::size_t>(row)) *
             static_cast<std::size_t>(n) +
         static_cast<std::size_t>(col);
}

}  // namespace vantage::cubemap

namespace vantage {

/// One bit per cube-map pixel, in the layout above (face-major, then row, then column).
class CubeBitmap {
 public:
  CubeBitmap() = default;
  explicit CubeBitmap(int resolution, bool value = false);

  int resolution() const noexcept { return n_; }
  std::size_t size() const noexcept { return bits_; }
  bool test(std::size_t k) const { return (words_[k >> 6] >> (k & 63)) & 1U; }
  bool test(int face, int row, int col) const { return test(cubemap::bitIndex(face, row, col, n_)); }
  void set(std::size_t k, bool value = true);
  void set(int face, int row, int col, bool value = true) { set(cubemap::bitIndex(face, row, col, n_), value); }

  std::size_t count() const;
  bool none() const;
  bool all() const { return count() == bits_; }
  bool isSubsetOf(const CubeBitmap& other) const;

  CubeBitmap& operator&=(const CubeBitmap& other);
  CubeBitmap& operator|=(const CubeBitmap& other);
  CubeBitmap operator~() const;
  friend CubeBitmap operator&(CubeBitmap a, const CubeBitmap& b) { return a &= b; }
  friend CubeBitmap operator|(CubeBitmap a, const CubeBitmap& b) { return a |= b; }
  bool operator==(const CubeBitmap& other) const = default;

  /// Sum of pixel solid angles of set bits.
  double solidAngle() const;

  /// docs/design.md §4 bit stream: bit k is bit (k mod 8), LSB first, of byte floor(k/8); base64.
  std::string toBase64() const;
  /// Inverse of toBase64; throws vantage::InputError with what was expected on bad input.
  static CubeBitmap fromBase64(int resolution, const std::string& text);

  const std::vector<std::uint64_t>& words() const noexcept { return words_; }
  /// A bitmap from its words (bit k of the layout is bit k % 64 of word k / 64); bits past the
  /// end are cleared. Throws InputError when the word count does not fit the resolution.
  static CubeBitmap fromWords(int resolution, std::vector<std::uint64_t> words);

 private:
  void checkCompatible(const CubeBitmap& other) const;
  void clearPadding();
  int n_ = 0;
  std::size_t bits_ = 0;
  std::vector<std::uint64_t> words_;
};

std::string base64Encode(const std::vector<std::uint8_t>& bytes);
/// Throws std::invalid_argument naming the offending character or length.
std::vector<std::uint8_t> base64Decode(const std::string& text);

}  // namespace vantage
