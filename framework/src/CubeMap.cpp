#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "vantage/CubeMap.h"
#include "vantage/Error.h"

namespace vantage::cubemap {

const FaceFrame& faceFrame(int face) {
  static const std::array<FaceFrame, kFaces> frames = {{
      {Vec3(1, 0, 0), Vec3(0, 0, -1), Vec3(0, -1, 0)},   // +X: (1, -tc, -sc)
      {Vec3(-1, 0, 0), Vec3(0, 0, 1), Vec3(0, -1, 0)},   // -X: (-1, -tc, sc)
      {Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)},     // +Y: (sc, 1, tc)
      {Vec3(0, -1, 0), Vec3(1, 0, 0), Vec3(0, 0, -1)},   // -Y: (sc, -1, -tc)
      {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, -1, 0)},    // +Z: (sc, -tc, 1)
      {Vec3(0, 0, -1), Vec3(-1, 0, 0), Vec3(0, -1, 0)},  // -Z: (-sc, -tc, -1)
  }};
  return frames.at(static_cast<std::size_t>(face));
}

const char* faceName(int face) {
  static const char* names[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return names[face];
}

Vec3 faceDirection(int face, double sc, double tc) {
  const auto& f = faceFrame(face);
  return f.axis + sc * f.sAxis + tc * f.tAxis;
}

Vec3 pixelCenter(int face, int row, int col, int n) {
  const double sc = 2.0 * (col + 0.5) / n - 1.0;
  const double tc = 2.0 * (row + 0.5) / n - 1.0;
  return faceDirection(face, sc, tc).normalized();
}

Vec3 pixelCorner(int face, int row, int col, int k, int n) {
  return faceDirection(face, 2.0 * (col + (k & 1)) / n - 1.0, 2.0 * (row + (k >> 1)) / n - 1.0);
}

int project(const Vec3& d, double& sc, double& tc) {
  const double ax = std::abs(d.x()), ay = std::abs(d.y()), az = std::abs(d.z());
  int face;
  if (ax >= ay && ax >= az) face = d.x() >= 0 ? 0 : 1;
  else if (ay >= az) face = d.y() >= 0 ? 2 : 3;
  else face = d.z() >= 0 ? 4 : 5;
  const auto& f = faceFrame(face);
  const double depth = d.dot(f.axis);
  sc = d.dot(f.sAxis) / depth;
  tc = d.dot(f.tAxis) / depth;
  return face;
}

Pixel locate(const Vec3& direction, int n) {
  double sc, tc;
  Pixel p;
  p.face = project(direction, sc, tc);
  auto index = [n](double c) {
    int i = static_cast<int>(std::floor((c + 1.0) * 0.5 * n));
    return std::clamp(i, 0, n - 1);
  };
  p.col = index(sc);
  p.row = index(tc);
  return p;
}

namespace {
double cornerTerm(double x, double y) { return std::atan2(x * y, std::sqrt(1.0 + x * x + y * y)); }
}  // namespace

double pixelSolidAngle(int row, int col, int n) {
  const double x0 = 2.0 * col / n - 1.0, x1 = 2.0 * (col + 1) / n - 1.0;
  const double y0 = 2.0 * row / n - 1.0, y1 = 2.0 * (row + 1) / n - 1.0;
  return cornerTerm(x1, y1) - cornerTerm(x0, y1) - cornerTerm(x1, y0) + cornerTerm(x0, y0);
}

}  // namespace vantage::cubemap

namespace vantage {

CubeBitmap::CubeBitmap(int resolution, bool value) : n_(resolution) {
  if (resolution < cubemap::kMinResolution || resolution > cubemap::kMaxResolution)
    throw Error(ErrorKind::Runtime, "cube-map resolution " + std::to_string(resolution) + " is outside [" +
                                        std::to_string(cubemap::kMinResolution) + ", " +
                                        std::to_string(cubemap::kMaxResolution) + "]");
  bits_ = static_cast<std::size_t>(cubemap::kFaces) * static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  words_.assign((bits_ + 63) / 64, value ? ~std::uint64_t{0} : 0);
  clearPadding();
}

void CubeBitmap::set(std::size_t k, bool value) {
  const std::uint64_t mask = std::uint64_t{1} << (k & 63);
  if (value) words_[k >> 6] |= mask;
  else words_[k >> 6] &= ~mask;
}

void CubeBitmap::clearPadding() {
  const std::size_t tail = bits_ & 63;
  if (tail != 0 && !words_.empty()) words_.back() &= (std::uint64_t{1} << tail) - 1;
}

std::size_t CubeBitmap::count() const {
  std::size_t c = 0;
  for (auto w : words_) c += static_cast<std::size_t>(std::popcount(w));
  return c;
}

bool CubeBitmap::none() const {
  for (auto w : words_)
    if (w) return false;
  return true;
}

void CubeBitmap::checkCompatible(const CubeBitmap& other) const {
  if (other.n_ != n_)
    throw Error(ErrorKind::Runtime, "cube-map cones of resolutions " + std::to_string(n_) + " and " +
                                        std::to_string(other.n_) + " cannot be combined");
}

bool CubeBitmap::isSubsetOf(const CubeBitmap& other) const {
  checkCompatible(other);
  for (std::size_t i = 0; i < words_.size(); ++i)
    if (words_[i] & ~other.words_[i]) return false;
  return true;
}

CubeBitmap& CubeBitmap::operator&=(const CubeBitmap& other) {
  checkCompatible(other);
  for (std::size_t i = 0; i < words_.size(); ++i) words_[i] &= other.words_[i];
  return *this;
}

CubeBitmap& CubeBitmap::operator|=(const CubeBitmap& other) {
  checkCompatible(other);
  for (std::size_t i = 0; i < words_.size(); ++i) words_[i] |= other.words_[i];
  return *this;
}

CubeBitmap CubeBitmap::operator~() const {
  CubeBitmap r = *this;
  for (auto& w : r.words_) w = ~w;
  r.clearPadding();
  return r;
}

double CubeBitmap::solidAngle() const {
  // Pixel solid angles depend on (row, col) only; count per position over the six faces.
  double total = 0;
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c < n_; ++c) {
      int k = 0;
      for (int f = 0; f < cubemap::kFaces; ++f) k += test(f, r, c) ? 1 : 0;
      if (k) total += k * cubemap::pixelSolidAngle(r, c, n_);
    }
  return total;
}

std::string CubeBitmap::toBase64() const {
  std::vector<std::uint8_t> bytes((bits_ + 7) / 8, 0);
  for (std::size_t k = 0; k < bits_; ++k)
    if (test(k)) bytes[k >> 3] = static_cast<std::uint8_t>(bytes[k >> 3] | (1U << (k & 7)));
  return base64Encode(bytes);
}

CubeBitmap CubeBitmap::fromWords(int resolution, std::vector<std::uint64_t> words) {
  CubeBitmap b(resolution, false);
  if (words.size() != b.words_.size())
    throw InputError("", "cube bitmap of resolution " + std::to_string(resolution) + " needs " + std::to_string(b.words_.size()) +
                             " words, got " + std::to_string(words.size()));
  b.words_ = std::move(words);
  b.clearPadding();
  return b;
}

CubeBitmap CubeBitmap::fromBase64(int resolution, const std::string& text) {
  CubeBitmap bitmap(resolution);
  std::vector<std::uint8_t> bytes;
  try {
    bytes = base64Decode(text);
  } catch (const std::invalid_argument& e) {
    throw InputError("", std::string("cube-map bits: ") + e.what());
  }
  if (bytes.size() != (bitmap.bits_ + 7) / 8)
    throw InputError("", "cube-map bits: expected " + std::to_string((bitmap.bits_ + 7) / 8) +
                             " bytes for resolution " + std::to_string(resolution) + ", got " +
                             std::to_string(bytes.size()));
  for (std::size_t k = 0; k < bitmap.bits_; ++k)
    if ((bytes[k >> 3] >> (k & 7)) & 1U) bitmap.set(k);
  return bitmap;
}

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string base64Encode(const std::vector<std::uint8_t>& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<std::uint32_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::vector<std::uint8_t> base64Decode(const std::string& text) {
  if (text.size() % 4 != 0)
    throw std::invalid_argument("base64 length " + std::to_string(text.size()) + " is not a multiple of 4");
  auto value = [](char ch, std::size_t pos) -> int {
    if (ch >= 'A' && ch <= 'Z') return ch - 'A';
    if (ch >= 'a' && ch <= 'z') return ch - 'a' + 26;
    if (ch >= '0' && ch <= '9') return ch - '0' + 52;
    if (ch == '+') return 62;
    if (ch == '/') return 63;
    throw std::invalid_argument("invalid base64 character at offset " + std::to_string(pos));
  };
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const int pad = (text[i + 3] == '=') + (text[i + 2] == '=' && text[i + 3] == '=');
    if ((pad && !last) || text[i] == '=' || text[i + 1] == '=' || (text[i + 2] == '=' && text[i + 3] != '='))
      throw std::invalid_argument("misplaced base64 padding near offset " + std::to_string(i));
    std::uint32_t v = static_cast<std::uint32_t>(value(text[i], i)) << 18 |
                      static_cast<std::uint32_t>(value(text[i + 1], i + 1)) << 12;
    if (pad < 2) v |= static_cast<std::uint32_t>(value(text[i + 2], i + 2)) << 6;
    if (pad < 1) v |= static_cast<std::uint32_t>(value(text[i + 3], i + 3));
    out.push_back(static_cast<std::uint8_t>(v >> 16));
    if (pad < 2) out.push_back(static_cast<std::uint8_t>(v >> 8));
    if (pad < 1) out.push_back(static_cast<std::uint8_t>(v));
  }
  return out;
}

}  // namespace vantage
