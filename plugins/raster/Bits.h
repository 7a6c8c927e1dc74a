#pragma once
// The raster backend's bitmap (Bits): a cube map laid out for drawing row spans, with the masks
// of rows that still have a pixel clear.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "vantage/CubeMap.h"

namespace vantage::plugins::raster {

/// A cube-map bitmap laid out for drawing: every row of every face starts a word of its own
/// (rowWords = ceil(N / 64) words a row), so that a span touches one row's words only; and for
/// each face a mask of its rows that still have a pixel clear, so that work on pixels that are
/// all set already can be skipped a row at a time. words() packs it into CubeBitmap's layout.
class Bits {
 public:
  /// track: keep the open-row masks (else every row counts as open).
  explicit Bits(int n, bool track = true)
      : track_(track), n_(n), rowWords_((n + 63) / 64), lastMask_(n % 64 == 0 ? ~0ULL : (1ULL << (n % 64)) - 1),
        words_(static_cast<std::size_t>(6 * n * rowWords_), 0), open_(static_cast<std::size_t>(6 * rowWords_)) {
    clear();
  }
  void clear() {
    std::fill(words_.begin(), words_.end(), 0);
    for (int f = 0; f < 6; ++f)
      for (int k = 0; k < rowWords_; ++k) {
        const int rows = std::min(64, n_ - 64 * k);
        open_[static_cast<std::size_t>(f * rowWords_ + k)] = rows == 64 ? ~0ULL : (1ULL << rows) - 1;
      }
  }
  /// Sets columns [c0, c1] of a row.
  [[gnu::always_inline]] void span(int face, int row, int c0, int c1) {
    c0 = std::max(c0, 0);
    c1 = std::min(c1, n_ - 1);
    if (c0 > c1) return;
    if (rowWords_ == 1) {  // N <= 64: a row is one word
      std::uint64_t& w = words_[static_cast<std::size_t>(face * n_ + row)];
      w |= (~0ULL << c0) & (~0ULL >> (63 - c1));
      if (track_ && w == lastMask_) open_[static_cast<std::size_t>(face)] &= ~(1ULL << row);
      return;
    }
    wideSpan(face, row, c0, c1);
  }
  [[gnu::always_inline]] void set(int face, int row, int col) { span(face, row, col, col); }
  /// True when columns [c0, c1] of a row are all set (clamped to the face).
  bool allSet(int face, int row, int c0, int c1) const {
    c0 = std::max(c0, 0);
    c1 = std::min(c1, n_ - 1);
    if (c0 > c1) return true;
    if (rowWords_ == 1) {
      const std::uint64_t m = (~0ULL << c0) & (~0ULL >> (63 - c1));
      return (words_[static_cast<std::size_t>(face * n_ + row)] & m) == m;
    }
    return wideAllSet(face, row, c0, c1);
  }

 private:
  // Rows of several words (N > 64), out of line so that the one-word paths above inline.
  void wideSpan(int face, int row, int c0, int c1) {
    std::uint64_t* w = rowPtr(face, row);
    const int w0 = c0 >> 6, w1 = c1 >> 6;
    const std::uint64_t first = ~0ULL << (c0 & 63), last = ~0ULL >> (63 - (c1 & 63));
    if (w0 == w1) {
      w[w0] |= first & last;
    } else {
      w[w0] |= first;
      for (int k = w0 + 1; k < w1; ++k) w[k] = ~0ULL;
      w[w1] |= last;
    }
    if (track_ && rowFull(w)) open_[openWord(face, row)] &= ~(1ULL << (row & 63));
  }
  bool wideAllSet(int face, int row, int c0, int c1) const {
    const std::uint64_t* w = rowPtr(face, row);
    const int w0 = c0 >> 6, w1 = c1 >> 6;
    const std::uint64_t first = ~0ULL << (c0 & 63), last = ~0ULL >> (63 - (c1 & 63));
    if (w0 == w1) return (w[w0] & first & last) == (first & last);
    if ((w[w0] & first) != first) return false;
    for (int k = w0 + 1; k < w1; ++k)
      if (w[k] != ~0ULL) return false;
    return (w[w1] & last) == last;
  }

 public:
  /// Calls fn(col) for every clear column in [c0, c1] of a row, in order, until fn returns
  /// false; returns false when it did.
  template <class Fn>
  bool forClear(int face, int row, int c0, int c1, Fn&& fn) const {
    c0 = std::max(c0, 0);
    c1 = std::min(c1, n_ - 1);
    const std::uint64_t* w = rowPtr(face, row);
    for (int k = c0 >> 6; k <= (c1 >> 6) && c0 <= c1; ++k) {
      const int lo = std::max(c0 - 64 * k, 0), hi = std::min(c1 - 64 * k, 63);
      std::uint64_t m = ~w[k] & (~0ULL << lo) & (~0ULL >> (63 - hi));
      while (m) {
        if (!fn(64 * k + std::countr_zero(m))) return false;
        m &= m - 1;
      }
    }
    return true;
  }
  /// Calls fn(row) for every row in [r0, r1] of a face that has a pixel clear, in order, until
  /// fn returns false; returns false when it did.
  template <class Fn>
  bool forOpenRows(int face, int r0, int r1, Fn&& fn) const {
    r0 = std::max(r0, 0);
    r1 = std::min(r1, n_ - 1);
    for (int k = r0 >> 6; k <= (r1 >> 6) && r0 <= r1; ++k) {
      std::uint64_t m = open_[static_cast<std::size_t>(face * rowWords_ + k)];
      const int lo = std::max(r0 - 64 * k, 0), hi = std::min(r1 - 64 * k, 63);
      m &= (~0ULL << lo) & (~0ULL >> (63 - hi));
      while (m) {
        const int row = 64 * k + std::countr_zero(m);
        if (!fn(row)) return false;
        m &= m - 1;
      }
    }
    return true;
  }
  /// True when every pixel of columns [c0, c1] in rows [r0, r1] of a face is set.
  bool rectSet(int face, int r0, int r1, int c0, int c1) const {
    if (rowWords_ == 1) {
      r0 = std::max(r0, 0);
      r1 = std::min(r1, n_ - 1);
      c0 = std::max(c0, 0);
      c1 = std::min(c1, n_ - 1);
      if (r0 > r1 || c0 > c1) return true;
      const std::uint64_t cols = (~0ULL << c0) & (~0ULL >> (63 - c1));
      std::uint64_t rows = open_[static_cast<std::size_t>(face)] & (~0ULL << r0) & (~0ULL >> (63 - r1));
      const std::uint64_t* w = words_.data() + static_cast<std::size_t>(face * n_);
      for (; rows; rows &= rows - 1)
        if ((w[std::countr_zero(rows)] & cols) != cols) return false;
      return true;
    }
    return forOpenRows(face, r0, r1, [&](int row) { return allSet(face, row, c0, c1); });
  }
  Bits& operator|=(const Bits& o) {
    for (std::size_t i = 0; i < words_.size(); ++i) words_[i] |= o.words_[i];
    refresh();
    return *this;
  }
  /// this |= (a & ~b)
  void orAndNot(const Bits& a, const Bits& b) {
    for (std::size_t i = 0; i < words_.size(); ++i) words_[i] |= a.words_[i] & ~b.words_[i];
    refresh();
  }
  /// The clear pixels, in CubeBitmap's layout (bit k of the layout = bit k % 64 of word k / 64).
  std::vector<std::uint64_t> inverted() const {
    std::vector<std::uint64_t> out((static_cast<std::size_t>(6) * n_ * n_ + 63) / 64, 0);
    std::size_t bit = 0;
    for (int f = 0; f < 6; ++f)
      for (int r = 0; r < n_; ++r) {
        const std::uint64_t* w = rowPtr(f, r);
        for (int k = 0; k < rowWords_; ++k, bit += 64) {
          const int len = std::min(64, n_ - 64 * k);
          const std::uint64_t v = ~w[k] & (len == 64 ? ~0ULL : (1ULL << len) - 1);
          const std::size_t q = bit >> 6;
          const unsigned o = bit & 63;
          out[q] |= v << o;
          if (o && o + static_cast<unsigned>(len) > 64) out[q + 1] |= v >> (64 - o);
          bit -= static_cast<std::size_t>(64 - len);
        }
      }
    return out;
  }

 private:
  std::uint64_t* rowPtr(int face, int row) { return words_.data() + static_cast<std::size_t>((face * n_ + row) * rowWords_); }
  const std::uint64_t* rowPtr(int face, int row) const { return words_.data() + static_cast<std::size_t>((face * n_ + row) * rowWords_); }
  bool rowFull(const std::uint64_t* w) const {
    for (int k = 0; k + 1 < rowWords_; ++k)
      if (w[k] != ~0ULL) return false;
    return (w[rowWords_ - 1] & lastMask_) == lastMask_;
  }
  std::size_t openWord(int face, int row) const { return static_cast<std::size_t>(face * rowWords_ + (row >> 6)); }
  void refresh() {
    if (!track_) return;
    for (int f = 0; f < 6; ++f)
      for (int r = 0; r < n_; ++r)
        if (rowFull(rowPtr(f, r))) open_[openWord(f, r)] &= ~(1ULL << (r & 63));
  }
  bool track_;
  int n_;
  int rowWords_;
  std::uint64_t lastMask_;  ///< the used bits of a row's last word
  std::vector<std::uint64_t> words_;
  std::vector<std::uint64_t> open_;  ///< per face, rowWords_ words: bit r = row r has a pixel clear
};

}  // namespace vantage::plugins::raster
