#include "plane_deflate.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace torsim::study_detail {
namespace {

constexpr int kMaxBits = 15;        // literal/length and distance codes (RFC 1951 §3.2.7)
constexpr int kMaxClBits = 7;       // the code-length code
constexpr std::size_t kMinRun = 4;  // repetitions coded as a match (deflate allows 3..258);
                                    // the tokenizer compares 4-byte words
constexpr std::size_t kMaxRun = 258;
constexpr int kEob = 256;
constexpr int kLitLen = 286;  // literal/length alphabet used (0..285)
constexpr int kCl = 19;       // code-length alphabet
constexpr int kDist = 30;     // distance alphabet
constexpr std::size_t kStoredMax = 65535;
static_assert(kMinRun == 4, "the tokenizer's word and 16-byte compares test 4 bytes");

/// Length code 257..285 of a match of length L (RFC 1951 §3.2.5): the code,
/// its extra bits and the base length they add to.
struct LengthCode {
  std::uint16_t symbol = 0;
  std::uint8_t extra = 0;
  std::uint16_t base = 0;
};

const std::array<LengthCode, kMaxRun + 1>& length_codes() {
  static const std::array<LengthCode, kMaxRun + 1> table = [] {
    constexpr std::array<std::uint16_t, 29> base = {3,  4,  5,  6,  7,  8,  9,   10,  11,  13,
                                                    15, 17, 19, 23, 27, 31, 35,  43,  51,  59,
                                                    67, 83, 99, 115, 131, 163, 195, 227, 258};
    constexpr std::array<std::uint8_t, 29> extra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                    2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    std::array<LengthCode, kMaxRun + 1> t{};
    for (std::size_t k = 0; k < base.size(); ++k)  // 258 ends as code 285 (k = 28 comes last)
      for (std::size_t l = base[k]; l < base[k] + (std::size_t{1} << extra[k]) && l <= kMaxRun; ++l)
        t[l] = {static_cast<std::uint16_t>(257 + k), extra[k], base[k]};
    return t;
  }();
  return table;
}

/// The order in which a dynamic block lists the code-length code's lengths.
constexpr std::array<std::uint8_t, kCl> kClOrder = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                    11, 4,  12, 3, 13, 2, 14, 1, 15};

/// Sorts keys (frequency << 16) | symbol ascending by frequency, ties by
/// symbol (they come in ascending): a stable radix sort, a byte of the
/// frequency a pass (std::sort's cost was a fifth of the encoder's).
void sort_by_frequency(std::uint64_t* key, int k) {
  std::uint64_t top = 0;
  for (int i = 0; i < k; ++i) top = std::max(top, key[i] >> 16);
  std::array<std::uint64_t, kLitLen> tmp;
  std::uint64_t* from = key;
  std::uint64_t* to = tmp.data();
  for (int shift = 16; (top >> (shift - 16)) != 0; shift += 8) {
    std::array<int, 257> count{};
    for (int i = 0; i < k; ++i) ++count[((from[i] >> shift) & 0xff) + 1];
    for (std::size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (int i = 0; i < k; ++i) to[count[(from[i] >> shift) & 0xff]++] = from[i];
    std::swap(from, to);
  }
  if (from != key) std::copy(from, from + k, key);
}

/// Lengths (≤ limit) of a minimum-redundancy prefix code for freq[0, n),
/// 0 where freq is 0; one used symbol gets length 1. Moffat & Katajainen's
/// in-place algorithm on the frequencies sorted ascending, then, where a
/// depth exceeds the limit, leaves moved down until Kraft's sum is 1 again.
void huffman_lengths(const std::uint32_t* freq, int n, int limit, std::uint8_t* len) {
  std::array<std::uint64_t, kLitLen> key;  // (frequency << 16) | symbol
  int k = 0;
  for (int s = 0; s < n; ++s) {
    len[s] = 0;
    if (freq[s] != 0) key[static_cast<std::size_t>(k++)] = (std::uint64_t{freq[s]} << 16) | static_cast<std::uint64_t>(s);
  }
  if (k == 0) return;
  if (k == 1) {
    len[key[0] & 0xffff] = 1;
    return;
  }
  sort_by_frequency(key.data(), k);
  std::array<std::int64_t, kLitLen> a;
  for (int i = 0; i < k; ++i) a[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(key[static_cast<std::size_t>(i)] >> 16);
  auto A = [&a](std::int64_t i) -> std::int64_t& { return a[static_cast<std::size_t>(i)]; };
  // First pass, left to right: pair the two smallest, leaving parent pointers.
  A(0) += A(1);
  std::int64_t root = 0, leaf = 2;
  for (std::int64_t next = 1; next < k - 1; ++next) {
    if (leaf >= k || A(root) < A(leaf)) {
      A(next) = A(root);
      A(root++) = next;
    } else {
      A(next) = A(leaf++);
    }
    if (leaf >= k || (root < next && A(root) < A(leaf))) {
      A(next) += A(root);
      A(root++) = next;
    } else {
      A(next) += A(leaf++);
    }
  }
  // Second pass, right to left: the internal nodes' depths.
  A(k - 2) = 0;
  for (std::int64_t next = k - 3; next >= 0; --next) A(next) = A(A(next)) + 1;
  // Third pass: the leaves' depths.
  std::int64_t avail = 1, used = 0, depth = 0, next = k - 1;
  root = k - 2;
  while (avail > 0) {
    while (root >= 0 && A(root) == depth) {
      ++used;
      --root;
    }
    while (avail > used) {
      A(next--) = depth;
      --avail;
    }
    avail = 2 * used;
    ++depth;
    used = 0;
  }
  // Depth counts, clamped to the limit; then Kraft's sum restored.
  std::array<std::uint32_t, kMaxBits + 1> bl{};
  bool over = false;
  for (int i = 0; i < k; ++i) {
    std::int64_t d = A(i);
    if (d > limit) {
      d = limit;
      over = true;
    }
    ++bl[static_cast<std::size_t>(d)];
  }
  if (over) {
    const auto L = static_cast<std::size_t>(limit);
    std::uint64_t total = 0;
    for (std::size_t l = 1; l <= L; ++l) total += std::uint64_t{bl[l]} << (L - l);
    while (total > (std::uint64_t{1} << L)) {
      --bl[L];
      for (std::size_t l = L - 1; l > 0; --l)
        if (bl[l] != 0) {
          --bl[l];
          bl[l + 1] += 2;
          break;
        }
      --total;
    }
  }
  // The least frequent symbols take the longest codes.
  int i = 0;
  for (int l = limit; l >= 1; --l)
    for (std::uint32_t c = bl[static_cast<std::size_t>(l)]; c > 0; --c)
      len[key[static_cast<std::size_t>(i++)] & 0xffff] = static_cast<std::uint8_t>(l);
}

std::uint8_t reverse8(std::uint32_t b) {
  b = (b & 0xf0) >> 4 | (b & 0x0f) << 4;
  b = (b & 0xcc) >> 2 | (b & 0x33) << 2;
  b = (b & 0xaa) >> 1 | (b & 0x55) << 1;
  return static_cast<std::uint8_t>(b);
}

/// The canonical codes of the lengths len[0, n) (RFC 1951 §3.2.2), bit-reversed
/// for a stream that is written least significant bit first.
void canonical_codes(const std::uint8_t* len, int n, std::uint16_t* code) {
  std::array<std::uint32_t, kMaxBits + 2> bl{}, next{};
  for (int s = 0; s < n; ++s) ++bl[len[s]];
  bl[0] = 0;
  std::uint32_t c = 0;
  for (std::size_t l = 1; l <= kMaxBits; ++l) {
    c = (c + bl[l - 1]) << 1;
    next[l] = c;
  }
  for (int s = 0; s < n; ++s) {
    const int l = len[s];
    if (l == 0) continue;
    const std::uint32_t v = next[static_cast<std::size_t>(l)]++;
    const std::uint32_t r = (std::uint32_t{reverse8(v & 0xff)} << 8 | reverse8((v >> 8) & 0xff)) >> (16 - l);
    code[s] = static_cast<std::uint16_t>(r);
  }
}

/// log2 c for counts c ≥ 1, from a table below 4096.
double fast_log2(std::uint32_t c) {
  static const std::array<float, 4096> table = [] {
    std::array<float, 4096> t{};
    for (std::size_t i = 1; i < t.size(); ++i) t[i] = static_cast<float>(std::log2(static_cast<double>(i)));
    return t;
  }();
  return c < table.size() ? table[c] : std::log2(static_cast<double>(c));
}

/// Bits out, least significant first (RFC 1951 §3.1.1), branch-free: after
/// each put the whole bytes go out (8 stored, nb / 8 kept), so fewer than 8
/// bits wait and a put of up to 32 fits; the buffer needs 8 bytes beyond the
/// last it receives. A hot loop works on a local copy (stores through
/// unsigned char* may alias a writer in memory, which keeps its fields there).
class BitWriter {
 public:
  explicit BitWriter(unsigned char* p) : p_(p) {}
  void put(std::uint32_t v, int k) {  // k ≤ 32
    acc_ |= std::uint64_t{v} << n_;
    n_ += k;
    std::memcpy(p_, &acc_, 8);  // little-endian: the first bits in the first byte
    p_ += n_ >> 3;
    acc_ >>= n_ & ~7;
    n_ &= 7;
  }
  /// Pads to a byte boundary.
  void align() {
    if (n_ > 0) *p_++ = static_cast<unsigned char>(acc_);
    n_ = 0;
    acc_ = 0;
  }
  void bytes(const unsigned char* src, std::size_t m) {  // after align()
    std::memcpy(p_, src, m);
    p_ += m;
  }
  unsigned char* pos() const { return p_; }

 private:
  unsigned char* p_;
  std::uint64_t acc_ = 0;
  int n_ = 0;
};
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "BitWriter stores words little-endian");

std::uint32_t load32(const unsigned char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

void stored_blocks(BitWriter& w, const unsigned char* p, std::size_t m) {
  for (std::size_t at = 0; at < m; at += kStoredMax) {
    const std::size_t len = std::min(kStoredMax, m - at);
    w.put(0, 3);  // BFINAL 0, BTYPE 00
    w.align();
    const unsigned char hdr[4] = {static_cast<unsigned char>(len), static_cast<unsigned char>(len >> 8),
                                  static_cast<unsigned char>(~len), static_cast<unsigned char>(~len >> 8)};
    w.bytes(hdr, 4);
    w.bytes(p + at, len);
  }
}

/// Distance code 0..29 of a match distance d ≥ 1 (RFC 1951 §3.2.5), its
/// extra bits and the base distance they add to.
struct DistanceCode {
  std::uint16_t symbol = 0;
  std::uint8_t extra = 0;
  std::uint32_t base = 0;
};
DistanceCode distance_code(std::size_t d) {
  if (d <= 4) return {static_cast<std::uint16_t>(d - 1), 0, static_cast<std::uint32_t>(d)};
  const std::size_t v = d - 1;
  int nb = 0;
  while ((v >> (nb + 1)) != 0) ++nb;  // floor(log2 v) ≥ 2
  const std::size_t half = (v >> (nb - 1)) & 1;
  return {static_cast<std::uint16_t>(2 * nb + half), static_cast<std::uint8_t>(nb - 1),
          static_cast<std::uint32_t>(((2 | half) << (nb - 1)) + 1)};
}

/// One plane: a dynamic-Huffman block whose matches are a byte's runs
/// (distance 1) and the plane's period (distance `period`: the same byte of
/// the previous sample of a multi-component variable), or stored blocks
/// where those are no longer.
void encode_plane(BitWriter& w, const unsigned char* p, std::size_t m, std::size_t period,
                  std::vector<std::uint16_t>& tok) {
  const auto& lengths = length_codes();
  std::array<std::uint32_t, kLitLen> freq{};
  std::array<std::uint32_t, kDist> dfreq{};
  const std::array<DistanceCode, 2> dist = {distance_code(1), distance_code(period)};
  std::uint64_t extra_bits = 0;
  tok.resize(m);
  std::uint16_t* tk_out = tok.data();
  std::size_t nt = 0;
  // A match needs its first 4 bytes equal to those 1 or `period` back: one
  // word compare a byte, mostly false on the noisy planes.
  const std::size_t back = period;  // ≥ 1
  for (std::size_t i = 0; i < m;) {
#if defined(__SSE2__)
    // Sixteen positions at a time: where no 4 bytes in a row equal those 1
    // (or `period`) back, the next 13 are literals; else up to the first such.
    if (i >= back && i + 16 <= m) {
      const __m128i here = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
      auto starts = [&here](const unsigned char* q) {
        const auto e = static_cast<std::uint32_t>(_mm_movemask_epi8(
            _mm_cmpeq_epi8(here, _mm_loadu_si128(reinterpret_cast<const __m128i*>(q)))));
        return e & (e >> 1) & (e >> 2) & (e >> 3) & 0x1fffu;
      };
      std::uint32_t c = starts(p + i - 1);
      if (back > 1) c |= starts(p + i - back);
      const std::size_t lits = c == 0 ? 13 : static_cast<std::size_t>(__builtin_ctz(c));
      for (std::size_t j = 0; j < lits; ++j) {
        tk_out[nt++] = p[i];
        ++freq[p[i++]];
      }
      if (lits == 13) continue;
    }
#endif
    const bool room = i >= 1 && i + kMinRun <= m;
    const std::uint32_t here = room ? load32(p + i) : 0;
    const bool near = room && here == load32(p + i - 1);
    const bool far_ok = room && back > 1 && i >= back && here == load32(p + i - back);
    if (!near && !far_ok) {
      tk_out[nt++] = p[i];
      ++freq[p[i++]];
      continue;
    }
    const std::size_t end = std::min(m, i + kMaxRun);
    std::size_t r1 = 0, rp = 0;
    if (near)
      while (i + r1 < end && p[i + r1] == p[i + r1 - 1]) ++r1;
    if (far_ok)
      while (i + rp < end && p[i + rp] == p[i + rp - back]) ++rp;
    const bool far = rp > r1;
    const std::size_t run = far ? rp : r1;
    const LengthCode& lc = lengths[run];
    const DistanceCode& dc = dist[far ? 1 : 0];
    tk_out[nt++] = static_cast<std::uint16_t>(256 + run + (far ? 512 : 0));
    ++freq[lc.symbol];
    ++dfreq[dc.symbol];
    extra_bits += lc.extra + dc.extra;
    i += run;
  }
  freq[kEob] = 1;
  // Near-random planes (the low mantissa bytes) are stored without building
  // a code: when the tokens' Shannon bound, plus about two header bits a used
  // symbol, saves less than 2 % of storing the plane (a dynamic code can do
  // no better than the bound).
  const double stored_bits = 8.0 * static_cast<double>(m) + 42.0 * static_cast<double>((m + kStoredMax - 1) / kStoredMax);
  if (m >= 64) {
    double h = static_cast<double>(extra_bits) + static_cast<double>(nt) * std::log2(static_cast<double>(nt));
    int used = 0;
    for (std::size_t b = 0; b < freq.size(); ++b)
      if (freq[b] != 0) {
        h -= static_cast<double>(freq[b]) * fast_log2(freq[b]);
        ++used;
      }
    if (h + 2.0 * used + 17 >= 0.98 * stored_bits) {
      stored_blocks(w, p, m);
      return;
    }
  }
  std::array<std::uint8_t, kLitLen> len;
  huffman_lengths(freq.data(), kLitLen, kMaxBits, len.data());
  int hlit = kLitLen;
  while (len[static_cast<std::size_t>(hlit - 1)] == 0) --hlit;  // ≥ 257: the end of block is used
  // The distance codes; with no match, distance 1's alone, of one bit (a
  // single one-bit code is the one incomplete code inflate accepts).
  if (dfreq[dist[0].symbol] == 0 && dfreq[dist[1].symbol] == 0) dfreq[dist[0].symbol] = 1;
  std::array<std::uint8_t, kDist> dlen;
  huffman_lengths(dfreq.data(), kDist, kMaxBits, dlen.data());
  int hdist = kDist;
  while (dlen[static_cast<std::size_t>(hdist - 1)] == 0) --hdist;
  // Code lengths, run-length coded with 16 (repeat the last 3–6 times),
  // 17 (3–10 zeros) and 18 (11–138 zeros).
  std::array<std::uint8_t, kLitLen + kDist> seq;
  std::copy(len.begin(), len.begin() + hlit, seq.begin());
  std::copy(dlen.begin(), dlen.begin() + hdist, seq.begin() + hlit);
  const int nseq = hlit + hdist;
  std::array<std::uint8_t, kLitLen + kDist> cl_sym, cl_extra;
  int ncl = 0;
  std::array<std::uint32_t, kCl> cl_freq{};
  auto emit = [&](int s, int x) {
    cl_sym[static_cast<std::size_t>(ncl)] = static_cast<std::uint8_t>(s);
    cl_extra[static_cast<std::size_t>(ncl++)] = static_cast<std::uint8_t>(x);
    ++cl_freq[static_cast<std::size_t>(s)];
  };
  for (int i = 0; i < nseq;) {
    const std::uint8_t v = seq[static_cast<std::size_t>(i)];
    int run = 1;
    while (i + run < nseq && seq[static_cast<std::size_t>(i + run)] == v) ++run;
    i += run;
    if (v == 0) {
      for (; run >= 11; run -= std::min(run, 138)) emit(18, std::min(run, 138) - 11);
      if (run >= 3) {
        emit(17, run - 3);
        run = 0;
      }
      for (; run > 0; --run) emit(0, 0);
    } else {
      emit(v, 0);
      --run;
      for (; run >= 3; run -= std::min(run, 6)) emit(16, std::min(run, 6) - 3);
      for (; run > 0; --run) emit(v, 0);
    }
  }
  std::array<std::uint8_t, kCl> cl_len;
  huffman_lengths(cl_freq.data(), kCl, kMaxClBits, cl_len.data());
  int hclen = kCl;
  while (hclen > 4 && cl_len[kClOrder[static_cast<std::size_t>(hclen - 1)]] == 0) --hclen;
  // Sizes in bits: this block against stored ones.
  constexpr std::array<int, 3> kRepeatBits = {2, 3, 7};  // extra bits of 16, 17, 18
  std::uint64_t bits = 3 + 5 + 5 + 4 + 3 * static_cast<std::uint64_t>(hclen) + extra_bits;
  for (int s = 0; s < hdist; ++s)
    bits += std::uint64_t{dfreq[static_cast<std::size_t>(s)]} * dlen[static_cast<std::size_t>(s)];
  for (int s = 0; s < kCl; ++s)
    bits += std::uint64_t{cl_freq[static_cast<std::size_t>(s)]} *
            (cl_len[static_cast<std::size_t>(s)] + (s >= 16 ? kRepeatBits[static_cast<std::size_t>(s - 16)] : 0));
  for (int s = 0; s < hlit; ++s)
    bits += std::uint64_t{freq[static_cast<std::size_t>(s)]} * len[static_cast<std::size_t>(s)];
  if (static_cast<double>(bits) >= stored_bits) {
    stored_blocks(w, p, m);
    return;
  }
  std::array<std::uint16_t, kLitLen> code{};
  std::array<std::uint16_t, kCl> cl_code{};
  std::array<std::uint16_t, kDist> dcode{};
  canonical_codes(len.data(), kLitLen, code.data());
  canonical_codes(dlen.data(), kDist, dcode.data());
  canonical_codes(cl_len.data(), kCl, cl_code.data());
  w.put(2 << 1, 3);  // BFINAL 0, BTYPE 10 (dynamic)
  w.put(static_cast<std::uint32_t>(hlit - 257), 5);
  w.put(static_cast<std::uint32_t>(hdist - 1), 5);
  w.put(static_cast<std::uint32_t>(hclen - 4), 4);
  for (int i = 0; i < hclen; ++i) w.put(cl_len[kClOrder[static_cast<std::size_t>(i)]], 3);
  for (int i = 0; i < ncl; ++i) {
    const int s = cl_sym[static_cast<std::size_t>(i)];
    w.put(cl_code[static_cast<std::size_t>(s)], cl_len[static_cast<std::size_t>(s)]);
    if (s >= 16) w.put(cl_extra[static_cast<std::size_t>(i)], kRepeatBits[static_cast<std::size_t>(s - 16)]);
  }
  // The symbols: code and length packed (code | length << 16).
  std::array<std::uint32_t, kLitLen> lit;
  for (std::size_t s = 0; s < lit.size(); ++s) lit[s] = code[s] | std::uint32_t{len[s]} << 16;
  std::array<std::uint32_t, 2> dsym;  // distance 1 and the period, with their extra bits
  for (std::size_t d = 0; d < 2; ++d) {
    const DistanceCode& dc = dist[d];
    const std::uint32_t extra = static_cast<std::uint32_t>((d == 1 ? period : 1) - dc.base);
    dsym[d] = (dcode[dc.symbol] | extra << dlen[dc.symbol]) | std::uint32_t(dlen[dc.symbol] + dc.extra) << 24;
  }
  BitWriter out = w;  // in registers for the loop
  const std::uint16_t* tk = tok.data();
  for (std::size_t i = 0; i < nt; ++i) {
    const std::uint16_t t = tk[i];
    if (t < 256) {
      out.put(lit[t] & 0xffff, static_cast<int>(lit[t] >> 16));
      continue;
    }
    const bool far = t >= 256 + 512;
    const std::size_t run = t - 256u - (far ? 512u : 0u);
    const LengthCode& lc = lengths[run];
    const std::uint32_t e = lit[lc.symbol];
    // The length's code and extra bits (≤ 20), then the distance's (≤ 28).
    out.put((e & 0xffff) | static_cast<std::uint32_t>(run - lc.base) << (e >> 16),
            static_cast<int>(e >> 16) + lc.extra);
    const std::uint32_t d = dsym[far ? 1 : 0];
    out.put(d & 0xffffff, static_cast<int>(d >> 24));
  }
  w = out;
  w.put(code[kEob], len[kEob]);
}

}  // namespace

std::string deflate_planes(const unsigned char* data, std::size_t n, std::size_t planes,
                           std::size_t period) {
  if (planes == 0 || n % planes != 0)
    throw std::invalid_argument("deflate_planes: " + std::to_string(n) + " bytes are not " +
                                std::to_string(planes) + " planes");
  const std::size_t m = n / planes;
  const std::size_t bound =
      n + planes * (6 * (m / kStoredMax + 1) + 8) + 64;  // stored blocks' worst case, header, end
  std::string out(bound, '\0');
  auto* base = reinterpret_cast<unsigned char*>(out.data());
  base[0] = 0x78;  // CMF: deflate, 32 KB window
  base[1] = 0x01;  // FLG: the fastest level, check bits ((0x78 << 8) | 0x01) % 31 == 0
  BitWriter w(base + 2);
  std::vector<std::uint16_t> tok;  // a plane's tokens
  for (std::size_t k = 0; k < planes && m > 0; ++k) encode_plane(w, data + k * m, m, std::clamp<std::size_t>(period, 1, 32768), tok);
  w.put(1 | (1 << 1), 3);  // BFINAL 1, BTYPE 01 (fixed codes): an empty final block
  w.put(0, 7);             // the end of block: fixed code 256 is seven 0 bits
  w.align();
  const uLong adler = adler32_z(adler32_z(0, nullptr, 0), data, n);
  unsigned char* p = w.pos();
  for (int s = 24; s >= 0; s -= 8) *p++ = static_cast<unsigned char>(adler >> s);
  out.resize(static_cast<std::size_t>(p - base));
  return out;
}

}  // namespace torsim::study_detail
