// LASzip (LAZ) point decompression, written from the LASzip format description (LASzip
// "compressed LAS" specification, M. Isenburg, "LASzip: lossless compression of LiDAR data",
// 2013, and the LAS 1.4 R15 point formats). Sections cited as [LZ §n]:
//   §1 the LASzip VLR ("laszip encoded", record id 22204): compressor, coder, version, options,
//      chunk size, special EVLRs, item list (type, size, version).
//   §2 the chunked point data: an I64 offset to the chunk table first, then chunks; every chunk
//      starts with one raw (uncompressed) point, followed by the arithmetic-coded rest.
//   §3 the chunk table (version 0): U32 version, U32 chunk count, then arithmetic-coded integer
//      deltas of the chunk point counts (variable chunking only) and of the chunk byte sizes.
//   §4 the entropy coder: a 32-bit range coder (Said / Pearlman style) with adaptive
//      multi-symbol and binary models, and the "integer compressor" (corrector = real - pred,
//      coded as the bit count k followed by k bits, the high 8 bits of which with a model).
//   §5 items version 2 (point formats 0-5): POINT10, GPSTIME11, RGB12, BYTE.
//   §6 items version 3 (point formats 6-10, "layered"): POINT14 with its nine layers
//      (channel/returns/XY, Z, classification, flags, intensity, scan angle, user data, point
//      source, GPS time), RGB14, RGBNIR14, BYTE14; one context per scanner channel; the chunk
//      header holds the point count and every layer's byte count, then the layers.
#include "laz.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

#include "terramap/core/error.hpp"

namespace terramap::io::detail {

namespace {

#if defined(__GNUC__)
#define LAZ_INLINE inline __attribute__((always_inline))
#define LAZ_LAMBDA_INLINE __attribute__((always_inline))
#define LAZ_NOINLINE __attribute__((noinline))
#define LAZ_LIKELY(x) __builtin_expect(!!(x), 1)
#define LAZ_UNLIKELY(x) __builtin_expect(!!(x), 0)
#else
#define LAZ_INLINE inline
#define LAZ_LAMBDA_INLINE
#define LAZ_NOINLINE
#define LAZ_LIKELY(x) (x)
#define LAZ_UNLIKELY(x) (x)
#endif

// ---------------------------------------------------------------------------------------------
// [LZ §4] entropy coder
constexpr uint32_t kMinLength = 0x01000000u;
constexpr uint32_t kMaxLength = 0xFFFFFFFFu;
constexpr uint32_t kDmLengthShift = 15;
constexpr uint32_t kDmMaxCount = 1u << kDmLengthShift;
constexpr uint32_t kBmLengthShift = 13;
constexpr uint32_t kBmMaxCount = 1u << kBmLengthShift;

// Decoder table sizes (speed only: any table gives the same symbols). LASzip's has n/4 to n/2
// slots (none below 17 symbols), so the binary search after the lookup often runs and
// mispredicts; ours: log2(n) + 2 bits, 8 to 10 bits, for more than 16 symbols, log2(n) + 3
// bits for the small models. At most 10 bits: decodeSymbol relies on table_shift >= 5.
constexpr uint32_t kTableBitsMin = 8, kTableBitsMax = 10, kTableBitsOverLog = 2, kSmallTableBitsOverLog = 3;
using ModelElem = uint16_t;

/// Adaptive multi-symbol model (decoder flavour: always with a lookup table).
struct SymbolModel {
  uint32_t n = 0, last_symbol = 0, table_size = 0, table_shift = 0;
  uint32_t total_count = 0, update_cycle = 0, until_update = 0;
  uint32_t epoch = 0;  ///< chunk epoch of the last reset (lazily created models)
  // 16-bit arrays (half the cache footprint): distribution < 2^15, decoder table < n <= 516,
  // a symbol count <= total count <= 2^15 + (n + 6) * 8 < 2^16
  ModelElem* distribution = nullptr;
  ModelElem* symbol_count = nullptr;
  ModelElem* decoder_table = nullptr;
  std::vector<ModelElem> store;

  void create(uint32_t symbols) {
    n = symbols;
    last_symbol = n - 1;
    if (n > 16) {
      uint32_t table_bits = 3;  // LASzip's
      while (n > (1u << (table_bits + 2))) ++table_bits;
      uint32_t lg = 0;
      while ((1u << lg) < n) ++lg;
      table_bits = std::max({table_bits, kTableBitsMin, std::min(lg + kTableBitsOverLog, kTableBitsMax)});
      table_bits = std::min(table_bits, kTableBitsMax);
      table_size = 1u << table_bits;
      table_shift = kDmLengthShift - table_bits;
    } else {
      // LASzip searches small models without a table; a table gives the same symbol (both
      // find the k with distribution[k] <= value / (length >> 15) < distribution[k + 1]) and
      // spares decodeSymbol a second code path
      uint32_t lg = 0;
      while ((1u << lg) < n) ++lg;
      const uint32_t table_bits = lg + kSmallTableBitsOverLog;  // <= 7 bits
      table_size = 1u << table_bits;
      table_shift = kDmLengthShift - table_bits;
    }
    // table slots 0..table_size + 2: see decodeSymbol for why value / (length >> 15) >> shift
    // can reach table_size + 1 (and t + 1 is read too)
    store.assign(2 * n + table_size + 3, 0);
    distribution = store.data();
    symbol_count = distribution + n;
    decoder_table = distribution + 2 * n;
  }
  void reset() {
    total_count = 0;
    update_cycle = n;
    for (uint32_t k = 0; k < n; ++k) symbol_count[k] = 1;
    update();
    until_update = update_cycle = (n + 6) >> 1;
  }
  LAZ_NOINLINE void update() {
    if ((total_count += update_cycle) > kDmMaxCount) {
      total_count = 0;
      for (uint32_t k = 0; k < n; ++k) total_count += (symbol_count[k] = (symbol_count[k] + 1) >> 1);
    }
    uint32_t sum = 0;
    const uint32_t scale = 0x80000000u / total_count;
    {
      // decoder_table[t] (t >= 1) = (number of symbols k with distribution[k] >> shift < t) - 1,
      // i.e. the symbol whose range holds the start of slot t; LASzip fills it with a
      // while loop per symbol, here a histogram and a prefix sum (no mispredicted loop exits)
      ModelElem* const tab = decoder_table;
      std::memset(tab, 0, (table_size + 3) * sizeof(ModelElem));
      for (uint32_t k = 0; k < n; ++k) {
        const uint32_t dk = (scale * sum) >> (31 - kDmLengthShift);
        distribution[k] = ModelElem(dk);
        sum += symbol_count[k];
        ++tab[(dk >> table_shift) + 1];  // dk < 2^15: index <= table_size
      }
      uint32_t run = 0;
      for (uint32_t t = 1; t <= table_size + 2; ++t) {
        run += tab[t];
        tab[t] = ModelElem(run - 1);
      }
      tab[0] = 0;
    }
    update_cycle = (5 * update_cycle) >> 2;
    const uint32_t max_cycle = (n + 6) << 3;
    if (update_cycle > max_cycle) update_cycle = max_cycle;
    until_update = update_cycle;
  }
};

struct BitModel {
  uint32_t bit_0_count = 1, bit_count = 2, bit_0_prob = 1u << (kBmLengthShift - 1);
  uint32_t update_cycle = 4, until_update = 4;
  void reset() { *this = BitModel(); }
  LAZ_NOINLINE void update() {
    if ((bit_count += update_cycle) > kBmMaxCount) {
      bit_count = (bit_count + 1) >> 1;
      bit_0_count = (bit_0_count + 1) >> 1;
      if (bit_0_count == bit_count) ++bit_count;
    }
    const uint32_t scale = 0x80000000u / bit_count;
    bit_0_prob = (bit_0_count * scale) >> (31 - kBmLengthShift);
    update_cycle = (5 * update_cycle) >> 2;
    if (update_cycle > 64) update_cycle = 64;
    until_update = update_cycle;
  }
};

/// Supplies more bytes to a decoder that ran out of its buffer (the file stream).
class ByteRefill {
 public:
  virtual ~ByteRefill() = default;
  /// Sets [p, e) to the next bytes (never empty) or throws.
  virtual void refill(const uint8_t*& p, const uint8_t*& e) = 0;
};

const uint8_t kZeros[8] = {0, 0, 0, 0, 0, 0, 0, 0};


struct ByteSpan {
  const uint8_t* p;
  const uint8_t* e;
};
/// Out-of-line refill (by value, so a decoder copied into locals stays in registers).
LAZ_NOINLINE ByteSpan refillBytes(ByteRefill* src, const uint8_t* p, const uint8_t* e) {
  if (!src) return ByteSpan{kZeros, kZeros + 8};  // a memory layer: zeros past its end
  src->refill(p, e);
  return ByteSpan{p, e};
}

/// The range decoder. The hot loops copy it into a local (value, length and the cursor then live
/// in registers: nothing else can alias them) and store it back after their points.
class ArithDecoder {
 public:
  const uint8_t* p = kZeros;
  const uint8_t* e = kZeros;
  ByteRefill* src = nullptr;  ///< null: a memory layer, zeros past its end
  uint32_t value = 0, length = kMaxLength;

  void init(const uint8_t* begin, const uint8_t* end, ByteRefill* source) {
    p = begin;
    e = end;
    src = source;
    length = kMaxLength;
    value = uint32_t(byte()) << 24;
    value |= uint32_t(byte()) << 16;
    value |= uint32_t(byte()) << 8;
    value |= uint32_t(byte());
    // The decoder keeps value < length (every step does, given it at the start): a valid
    // stream never starts with FF FF FF FF, a corrupt one is clamped, so decodeSymbol's table
    // index needs no bounds check.
    if (value == kMaxLength) value = kMaxLength - 1;
  }
  LAZ_INLINE uint32_t byte() {
    if (LAZ_UNLIKELY(p >= e)) {
      const ByteSpan b = refillBytes(src, p, e);
      p = b.p;
      e = b.e;
    }
    return *p++;
  }
  /// After a symbol: renormalise when length < 2^24, without a data-dependent branch when at
  /// least 4 bytes are buffered (a shift of 0 bytes is a no-op).
  LAZ_INLINE void renormSymbol() {
    if (LAZ_LIKELY(p + 4 <= e)) {
      const uint32_t shift = uint32_t(__builtin_clz(length | 1)) & ~7u;  // 0, 8, 16 or 24
      uint32_t w;
      std::memcpy(&w, p, 4);
      w = __builtin_bswap32(w);
      value = uint32_t(((uint64_t(value) << 32) | w) >> (32 - shift));
      length <<= shift;
      p += shift >> 3;
      return;
    }
    if (length < kMinLength) renorm();
  }
  LAZ_INLINE void renorm() {
    if (LAZ_LIKELY(e - p >= 4)) {
      // 1 to 3 bytes at once (length is never 0: clz < 32)
      const uint32_t shift = uint32_t(__builtin_clz(length | 1)) & ~7u;  // 8, 16 or 24
      uint32_t w;
      std::memcpy(&w, p, 4);
      w = __builtin_bswap32(w);
      value = (value << shift) | (w >> (32 - shift));
      length <<= shift;
      p += shift >> 3;
      return;
    }
    do {
      value = (value << 8) | byte();
    } while ((length <<= 8) < kMinLength);
  }
  LAZ_INLINE uint32_t decodeBit(BitModel& m) {
    const uint32_t x = m.bit_0_prob * (length >> kBmLengthShift);
    uint32_t sym;
    if (value < x) {
      sym = 0;
      length = x;
      ++m.bit_0_count;
    } else {
      sym = 1;
      value -= x;
      length -= x;
    }
    renormSymbol();
    if (--m.until_update == 0) m.update();
    return sym;
  }
  LAZ_INLINE uint32_t decodeSymbol(SymbolModel& m) {
    uint32_t n, sym, x, y = length;
    {
      const uint32_t dv = value / (length >>= kDmLengthShift);
      uint32_t t = dv >> m.table_shift;
      // value < length (see init), length >= 2^24: dv < 2^15 + 2^15 / 2^9 = 2^15 + 64, so
      // t <= (2^15 + 63) >> table_shift <= table_size + 1 (table_shift >= 5); slots up to
      // table_size + 2 exist and hold n - 1
      sym = m.decoder_table[t];
      n = m.decoder_table[t + 1] + 1;
      while (n > sym + 1) {
        const uint32_t k = (sym + n) >> 1;
        const bool gt = m.distribution[k] > dv;
        n = gt ? k : n;
        sym = gt ? sym : k;
      }
      x = m.distribution[sym] * length;
      // distribution[n] is symbol_count[0]: readable, and unused for the last symbol
      const uint32_t y1 = m.distribution[sym + 1] * length;
      y = sym != m.last_symbol ? y1 : y;
    }
    value -= x;
    length = y - x;
    renormSymbol();
    ++m.symbol_count[sym];
    if (--m.until_update == 0) m.update();
    return sym;
  }
  LAZ_INLINE uint32_t readShort() {
    const uint32_t sym = value / (length >>= 16);
    value -= length * sym;
    renormSymbol();
    return sym & 0xFFFFu;
  }
  LAZ_INLINE uint32_t readBits(uint32_t bits) {
    if (bits > 19) {
      const uint32_t lo = readShort();
      bits -= 16;  // at most 32 - 16 = 16 left
      const uint32_t hi = readBitsShort(bits);
      return (hi << 16) | lo;
    }
    return readBitsShort(bits);
  }
  LAZ_INLINE uint32_t readBitsShort(uint32_t bits) {
    const uint32_t sym = value / (length >>= bits);
    value -= length * sym;
    renormSymbol();
    return sym;
  }
  LAZ_INLINE uint32_t readInt() {
    const uint32_t lo = readShort();
    const uint32_t hi = readShort();
    return (hi << 16) | lo;
  }
};

/// [LZ §4] integer compressor: decodes real = pred + corrector within a `bits`-wide range.
struct IntDecoder {
  uint32_t bits = 32, contexts = 1, bits_high = 8, corr_bits = 32, corr_range = 0;
  uint32_t k = 0;
  std::vector<SymbolModel> m_bits;
  BitModel corr0;
  std::vector<SymbolModel> m_corr;  // index 1..corr_bits

  void setup(uint32_t nbits, uint32_t ncontexts) {
    bits = nbits;
    contexts = ncontexts;
    if (bits && bits < 32) {
      corr_bits = bits;
      corr_range = 1u << bits;
    } else {
      corr_bits = 32;
      corr_range = 0;
    }
    m_bits.assign(contexts, SymbolModel());
    for (auto& m : m_bits) m.create(corr_bits + 1);
    m_corr.assign(corr_bits + 1, SymbolModel());
    for (uint32_t i = 1; i <= corr_bits; ++i) m_corr[i].create(i <= bits_high ? (1u << i) : (1u << bits_high));
  }
  void reset() {
    for (auto& m : m_bits) m.reset();
    corr0.reset();
    for (uint32_t i = 1; i <= corr_bits; ++i) m_corr[i].reset();
    k = 0;
  }
  LAZ_INLINE int32_t readCorrector(ArithDecoder& d, SymbolModel& mb) {
    k = d.decodeSymbol(mb);
    uint32_t c;
    if (k) {
      c = d.decodeSymbol(m_corr[k]);  // the high bits_high bits (all of them when k <= bits_high)
      if (k > bits_high) {
        const uint32_t k1 = k - bits_high;
        const uint32_t c1 = d.readBits(k1);
        c = (c << k1) | c1;
      }
      // c >= 2^(k-1): c + 1, else c - (2^k - 1) (branch free: the sign is a coin toss)
      const uint32_t neg = uint32_t(c < (1u << (k - 1)));
      c = c + 1 - uint32_t(uint64_t(neg) << k);  // k can be 32
    } else {
      c = d.decodeBit(corr0);
    }
    return int32_t(c);
  }
  LAZ_INLINE int32_t decompress(ArithDecoder& d, int32_t pred, uint32_t context) {
    uint32_t real = uint32_t(pred) + uint32_t(readCorrector(d, m_bits[context]));
    // below 0: + corr_range, else at or above corr_range: - corr_range (corr_range 0: 32 bits)
    const uint32_t up = real + corr_range, down = real - corr_range;
    real = int32_t(real) < 0 ? up : (real >= corr_range ? down : real);
    return int32_t(real);
  }
};

struct Median5 {
  int32_t v[5] = {0, 0, 0, 0, 0};
  bool high = true;
  void init() {
    v[0] = v[1] = v[2] = v[3] = v[4] = 0;
    high = true;
  }
  LAZ_INLINE void add(int32_t x) {
    if (high) {
      if (x < v[2]) {
        v[4] = v[3];
        v[3] = v[2];
        if (x < v[0]) {
          v[2] = v[1];
          v[1] = v[0];
          v[0] = x;
        } else if (x < v[1]) {
          v[2] = v[1];
          v[1] = x;
        } else {
          v[2] = x;
        }
      } else {
        if (x < v[3]) {
          v[4] = v[3];
          v[3] = x;
        } else {
          v[4] = x;
        }
        high = false;
      }
    } else {
      if (v[2] < x) {
        v[0] = v[1];
        v[1] = v[2];
        if (v[4] < x) {
          v[2] = v[3];
          v[3] = v[4];
          v[4] = x;
        } else if (v[3] < x) {
          v[2] = v[3];
          v[3] = x;
        } else {
          v[2] = x;
        }
      } else {
        if (v[1] < x) {
          v[0] = v[1];
          v[1] = x;
        } else {
          v[0] = x;
        }
        high = true;
      }
    }
  }
  LAZ_INLINE int32_t get() const { return v[2]; }
};

// [LZ §5] return-number contexts (5.1, POINT10)
const uint8_t kReturnMap[8][8] = {
    {15, 14, 13, 12, 11, 10, 9, 8}, {14, 0, 1, 3, 6, 10, 10, 9},   {13, 1, 2, 4, 7, 11, 11, 10},
    {12, 3, 4, 5, 8, 12, 12, 11},   {11, 6, 7, 8, 9, 13, 13, 12},  {10, 10, 11, 12, 13, 14, 14, 13},
    {9, 10, 11, 12, 13, 14, 15, 14}, {8, 9, 10, 11, 12, 13, 14, 15}};
const uint8_t kReturnLevel[8][8] = {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 0, 1, 2, 3, 4, 5, 6}, {2, 1, 0, 1, 2, 3, 4, 5},
                                    {3, 2, 1, 0, 1, 2, 3, 4}, {4, 3, 2, 1, 0, 1, 2, 3}, {5, 4, 3, 2, 1, 0, 1, 2},
                                    {6, 5, 4, 3, 2, 1, 0, 1}, {7, 6, 5, 4, 3, 2, 1, 0}};

// [LZ §6] return-number contexts for 4-bit returns (POINT14)
const uint8_t kReturnMap6[16][16] = {
    {0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5}, {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
    {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3}, {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
    {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};
const uint8_t kReturnLevel8[16][16] = {
    {0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7, 7, 7, 7}, {1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7, 7, 7},
    {2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7, 7}, {3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7},
    {4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7}, {5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7},
    {6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7}, {7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7},
    {7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7}, {7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6},
    {7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5}, {7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4},
    {7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3}, {7, 7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2},
    {7, 7, 7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1}, {7, 7, 7, 7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0}};

LAZ_INLINE uint32_t zeroBit0(uint32_t n) { return n & ~1u; }
LAZ_INLINE uint8_t u8Fold(int32_t n) { return uint8_t(n < 0 ? n + 256 : (n > 255 ? n - 256 : n)); }
LAZ_INLINE int32_t u8Clamp(int32_t n) { return n <= 0 ? 0 : (n >= 255 ? 255 : n); }

LAZ_INLINE uint16_t ld16(const uint8_t* p) { uint16_t v; std::memcpy(&v, p, 2); return v; }
LAZ_INLINE uint32_t ld32(const uint8_t* p) { uint32_t v; std::memcpy(&v, p, 4); return v; }
LAZ_INLINE uint64_t ld64(const uint8_t* p) { uint64_t v; std::memcpy(&v, p, 8); return v; }
LAZ_INLINE void st16(uint8_t* p, uint16_t v) { std::memcpy(p, &v, 2); }
LAZ_INLINE void st32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }
LAZ_INLINE void st64(uint8_t* p, uint64_t v) { std::memcpy(p, &v, 8); }

/// A lazily created model that is reset once per chunk (epoch) on first use.
LAZ_INLINE SymbolModel& lazyModel(SymbolModel& m, uint32_t symbols, uint32_t epoch) {
  if (m.n == 0) m.create(symbols);
  if (m.epoch != epoch) {
    m.reset();
    m.epoch = epoch;
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// [LZ §5] version 2 items (pointwise chunked, one arithmetic stream per chunk)

struct Point10V2 {
  uint8_t last[20];
  uint16_t last_intensity[16];
  int32_t last_height[8];
  Median5 mx[16], my[16];
  SymbolModel m_changed, m_scan_angle[2];
  std::vector<SymbolModel> m_bit_byte, m_class, m_user;
  IntDecoder ic_intensity, ic_psid, ic_dx, ic_dy, ic_z;
  uint32_t epoch = 0;

  Point10V2() : m_bit_byte(256), m_class(256), m_user(256) {
    m_changed.create(64);
    m_scan_angle[0].create(256);
    m_scan_angle[1].create(256);
    ic_intensity.setup(16, 4);
    ic_psid.setup(16, 1);
    ic_dx.setup(32, 2);
    ic_dy.setup(32, 22);
    ic_z.setup(32, 20);
  }
  void init(const uint8_t* item, uint32_t chunk_epoch) {
    epoch = chunk_epoch;
    for (int i = 0; i < 16; ++i) {
      mx[i].init();
      my[i].init();
      last_intensity[i] = 0;
      last_height[i / 2] = 0;
    }
    m_changed.reset();
    m_scan_angle[0].reset();
    m_scan_angle[1].reset();
    ic_intensity.reset();
    ic_psid.reset();
    ic_dx.reset();
    ic_dy.reset();
    ic_z.reset();
    std::memcpy(last, item, 20);
  }
  LAZ_INLINE void read(ArithDecoder& d, uint8_t* item) {
    uint32_t r, n, m, l;
    const uint32_t changed = d.decodeSymbol(m_changed);
    if (changed) {
      if (changed & 32) last[14] = uint8_t(d.decodeSymbol(lazyModel(m_bit_byte[last[14]], 256, epoch)));
      r = last[14] & 7;
      n = (last[14] >> 3) & 7;
      m = kReturnMap[n][r];
      l = kReturnLevel[n][r];
      if (changed & 16) {
        const uint16_t v = uint16_t(ic_intensity.decompress(d, last_intensity[m], m < 3 ? m : 3));
        last_intensity[m] = v;
        st16(last + 12, v);
      } else {
        st16(last + 12, last_intensity[m]);
      }
      if (changed & 8) last[15] = uint8_t(d.decodeSymbol(lazyModel(m_class[last[15]], 256, epoch)));
      if (changed & 4) {
        const int32_t v = int32_t(d.decodeSymbol(m_scan_angle[(last[14] >> 6) & 1]));
        last[16] = u8Fold(v + last[16]);
      }
      if (changed & 2) last[17] = uint8_t(d.decodeSymbol(lazyModel(m_user[last[17]], 256, epoch)));
      if (changed & 1) st16(last + 18, uint16_t(ic_psid.decompress(d, ld16(last + 18), 0)));
    } else {
      r = last[14] & 7;
      n = (last[14] >> 3) & 7;
      m = kReturnMap[n][r];
      l = kReturnLevel[n][r];
    }
    int32_t diff = ic_dx.decompress(d, mx[m].get(), n == 1);
    st32(last, ld32(last) + uint32_t(diff));
    mx[m].add(diff);
    uint32_t k_bits = ic_dx.k;
    diff = ic_dy.decompress(d, my[m].get(), (n == 1) + (k_bits < 20 ? zeroBit0(k_bits) : 20));
    st32(last + 4, ld32(last + 4) + uint32_t(diff));
    my[m].add(diff);
    k_bits = (ic_dx.k + ic_dy.k) / 2;
    const int32_t z = ic_z.decompress(d, last_height[l], (n == 1) + (k_bits < 18 ? zeroBit0(k_bits) : 18));
    st32(last + 8, uint32_t(z));
    last_height[l] = z;
    std::memcpy(item, last, 20);
  }
};

constexpr int32_t kGpsMulti = 500;
constexpr int32_t kGpsMultiMinus = -10;

struct GpsTime11V2 {
  static constexpr int32_t kUnchanged = kGpsMulti - kGpsMultiMinus + 1;  // 511
  static constexpr int32_t kCodeFull = kGpsMulti - kGpsMultiMinus + 2;   // 512
  static constexpr int32_t kTotal = kGpsMulti - kGpsMultiMinus + 6;      // 516
  uint32_t last = 0, next = 0;
  uint64_t last_gps[4];
  int32_t last_diff[4];
  int32_t extreme[4];
  SymbolModel m_multi, m_0diff;
  IntDecoder ic;
  GpsTime11V2() {
    m_multi.create(kTotal);
    m_0diff.create(6);
    ic.setup(32, 9);
  }
  void init(const uint8_t* item) {
    last = next = 0;
    for (int i = 0; i < 4; ++i) last_diff[i] = extreme[i] = 0, last_gps[i] = 0;
    m_multi.reset();
    m_0diff.reset();
    ic.reset();
    last_gps[0] = ld64(item);
  }
  LAZ_INLINE void newSequence(ArithDecoder& d) {
    next = (next + 1) & 3;
    uint64_t hi = uint32_t(ic.decompress(d, int32_t(uint32_t(last_gps[last] >> 32)), 8));
    last_gps[next] = (hi << 32) | d.readInt();
    last = next;
    last_diff[last] = 0;
    extreme[last] = 0;
  }
  LAZ_INLINE void read(ArithDecoder& d, uint8_t* item) {
    for (int guard = 0;; ++guard) {
      if (guard > 4) break;  // a valid stream switches sequence at most once per point
      if (last_diff[last] == 0) {
        const int32_t multi = int32_t(d.decodeSymbol(m_0diff));
        if (multi == 1) {
          last_diff[last] = ic.decompress(d, 0, 0);
          last_gps[last] += uint64_t(int64_t(last_diff[last]));
          extreme[last] = 0;
        } else if (multi == 2) {
          newSequence(d);
        } else if (multi > 2) {
          last = (last + uint32_t(multi) - 2) & 3;
          continue;
        }
      } else {
        int32_t multi = int32_t(d.decodeSymbol(m_multi));
        if (multi == 1) {
          last_gps[last] += uint64_t(int64_t(ic.decompress(d, last_diff[last], 1)));
          extreme[last] = 0;
        } else if (multi < kUnchanged) {
          int32_t gd;
          const uint32_t ld = uint32_t(last_diff[last]);
          if (multi == 0) {
            gd = ic.decompress(d, 0, 7);
            if (++extreme[last] > 3) last_diff[last] = gd, extreme[last] = 0;
          } else if (multi < kGpsMulti) {
            gd = ic.decompress(d, int32_t(uint32_t(multi) * ld), multi < 10 ? 2 : 3);
          } else if (multi == kGpsMulti) {
            gd = ic.decompress(d, int32_t(uint32_t(kGpsMulti) * ld), 4);
            if (++extreme[last] > 3) last_diff[last] = gd, extreme[last] = 0;
          } else {
            multi = kGpsMulti - multi;
            if (multi > kGpsMultiMinus) {
              gd = ic.decompress(d, int32_t(uint32_t(multi) * ld), 5);
            } else {
              gd = ic.decompress(d, int32_t(uint32_t(kGpsMultiMinus) * ld), 6);
              if (++extreme[last] > 3) last_diff[last] = gd, extreme[last] = 0;
            }
          }
          last_gps[last] += uint64_t(int64_t(gd));
        } else if (multi == kCodeFull) {
          newSequence(d);
        } else if (multi > kCodeFull) {
          last = (last + uint32_t(multi - kCodeFull)) & 3;
          continue;
        }
      }
      break;
    }
    st64(item, last_gps[last]);
  }
};

/// RGB coding shared by RGB12 v2 and RGB14 / RGBNIR14 v3 ([LZ §5.3], [LZ §6.2]).
struct RgbModels {
  SymbolModel m_used, m_diff[6];
  void create() {
    m_used.create(128);
    for (auto& m : m_diff) m.create(256);
  }
  void reset() {
    m_used.reset();
    for (auto& m : m_diff) m.reset();
  }
  LAZ_INLINE void read(ArithDecoder& d, uint16_t* last, uint8_t* item) {
    const uint32_t sym = d.decodeSymbol(m_used);
    uint16_t c0, c1, c2;
    int32_t diff;
    if (sym & 1)
      c0 = u8Fold(int32_t(d.decodeSymbol(m_diff[0])) + (last[0] & 255));
    else
      c0 = last[0] & 0xFF;
    if (sym & 2)
      c0 |= uint16_t(u8Fold(int32_t(d.decodeSymbol(m_diff[1])) + (last[0] >> 8)) << 8);
    else
      c0 |= last[0] & 0xFF00;
    if (sym & 64) {
      diff = (c0 & 0xFF) - (last[0] & 0xFF);
      if (sym & 4)
        c1 = u8Fold(int32_t(d.decodeSymbol(m_diff[2])) + u8Clamp(diff + (last[1] & 255)));
      else
        c1 = last[1] & 0xFF;
      if (sym & 16) {
        diff = (diff + ((c1 & 0xFF) - (last[1] & 0xFF))) / 2;
        c2 = u8Fold(int32_t(d.decodeSymbol(m_diff[4])) + u8Clamp(diff + (last[2] & 255)));
      } else {
        c2 = last[2] & 0xFF;
      }
      diff = (c0 >> 8) - (last[0] >> 8);
      if (sym & 8)
        c1 |= uint16_t(u8Fold(int32_t(d.decodeSymbol(m_diff[3])) + u8Clamp(diff + (last[1] >> 8))) << 8);
      else
        c1 |= last[1] & 0xFF00;
      if (sym & 32) {
        diff = (diff + ((c1 >> 8) - (last[1] >> 8))) / 2;
        c2 |= uint16_t(u8Fold(int32_t(d.decodeSymbol(m_diff[5])) + u8Clamp(diff + (last[2] >> 8))) << 8);
      } else {
        c2 |= last[2] & 0xFF00;
      }
    } else {
      c1 = c0;
      c2 = c0;
    }
    last[0] = c0;
    last[1] = c1;
    last[2] = c2;
    st16(item, c0);
    st16(item + 2, c1);
    st16(item + 4, c2);
  }
};

struct Rgb12V2 {
  uint16_t last[3];
  RgbModels models;
  Rgb12V2() { models.create(); }
  void init(const uint8_t* item) {
    models.reset();
    last[0] = ld16(item);
    last[1] = ld16(item + 2);
    last[2] = ld16(item + 4);
  }
  LAZ_INLINE void read(ArithDecoder& d, uint8_t* item) { models.read(d, last, item); }
};

struct ByteV2 {
  uint32_t n = 0;
  std::vector<uint8_t> last;
  std::vector<SymbolModel> m;
  void setup(uint32_t count) {
    n = count;
    last.assign(n, 0);
    m.assign(n, SymbolModel());
    for (auto& x : m) x.create(256);
  }
  void init(const uint8_t* item) {
    for (auto& x : m) x.reset();
    std::memcpy(last.data(), item, n);
  }
  LAZ_INLINE void read(ArithDecoder& d, uint8_t* item) {
    for (uint32_t i = 0; i < n; ++i) {
      last[i] = u8Fold(int32_t(last[i]) + int32_t(d.decodeSymbol(m[i])));
      item[i] = last[i];
    }
  }
};

// ---------------------------------------------------------------------------------------------
// [LZ §6] version 3 items (layered chunks)

enum Layer { kChannelReturnsXY, kZ, kClass, kFlags, kIntensity, kScanAngle, kUserData, kPointSource, kGpsTime,
             kNumLayers };

struct P14 {
  int32_t X, Y, Z;
  uint16_t intensity;
  uint8_t ret, nret, class_flags, channel, sdf, eofl, classification, user_data;
  int16_t scan_angle;
  uint16_t psid;
  uint64_t gps;
  bool gps_change;
};

LAZ_INLINE void parseP14(const uint8_t* r, P14& p) {
  p.X = int32_t(ld32(r));
  p.Y = int32_t(ld32(r + 4));
  p.Z = int32_t(ld32(r + 8));
  p.intensity = ld16(r + 12);
  p.ret = r[14] & 15;
  p.nret = r[14] >> 4;
  p.class_flags = r[15] & 15;
  p.channel = (r[15] >> 4) & 3;
  p.sdf = (r[15] >> 6) & 1;
  p.eofl = r[15] >> 7;
  p.classification = r[16];
  p.user_data = r[17];
  p.scan_angle = int16_t(ld16(r + 18));
  p.psid = ld16(r + 20);
  p.gps = ld64(r + 22);
  p.gps_change = false;
}
LAZ_INLINE void storeP14(const P14& p, uint8_t* r) {
  st32(r, uint32_t(p.X));
  st32(r + 4, uint32_t(p.Y));
  st32(r + 8, uint32_t(p.Z));
  st16(r + 12, p.intensity);
  r[14] = uint8_t(p.ret | (p.nret << 4));
  r[15] = uint8_t(p.class_flags | (p.channel << 4) | (p.sdf << 6) | (p.eofl << 7));
  r[16] = p.classification;
  r[17] = p.user_data;
  st16(r + 18, uint16_t(p.scan_angle));
  st16(r + 20, p.psid);
  st64(r + 22, p.gps);
}

struct P14Context {
  bool unused = true;
  bool created = false;
  P14 last;
  uint16_t last_intensity[8];
  Median5 mx[12], my[12];
  int32_t last_Z[8];
  SymbolModel m_changed[8], m_channel, m_nret[16], m_rn[16], m_rn_gps_same;
  IntDecoder ic_dX, ic_dY, ic_Z;
  SymbolModel m_class[64], m_flags[64], m_user[64];
  IntDecoder ic_intensity, ic_scan_angle, ic_psid;
  uint32_t g_last = 0, g_next = 0;
  uint64_t last_gps[4];
  int32_t last_gps_diff[4];
  int32_t extreme[4];
  SymbolModel m_gps_multi, m_gps_0diff;
  IntDecoder ic_gps;
};

struct Point14V3 {
  static constexpr int32_t kCodeFull = kGpsMulti - kGpsMultiMinus + 1;  // 511
  static constexpr int32_t kTotal = kGpsMulti - kGpsMultiMinus + 5;     // 515
  ArithDecoder dec[kNumLayers];
  bool changed[kNumLayers];
  std::unique_ptr<P14Context> ctx[4];
  uint32_t current = 0;
  uint32_t epoch = 0;

  void initContext(uint32_t c, const P14& item) {
    if (!ctx[c]) ctx[c].reset(new P14Context());
    P14Context& x = *ctx[c];
    if (!x.created) {
      for (auto& m : x.m_changed) m.create(128);
      x.m_channel.create(3);
      x.m_rn_gps_same.create(13);
      x.ic_dX.setup(32, 2);
      x.ic_dY.setup(32, 22);
      x.ic_Z.setup(32, 20);
      x.ic_intensity.setup(16, 4);
      x.ic_scan_angle.setup(16, 2);
      x.ic_psid.setup(16, 1);
      x.m_gps_multi.create(kTotal);
      x.m_gps_0diff.create(5);
      x.ic_gps.setup(32, 9);
      x.created = true;
    }
    for (auto& m : x.m_changed) m.reset();
    x.m_channel.reset();
    x.m_rn_gps_same.reset();
    x.ic_dX.reset();
    x.ic_dY.reset();
    for (int i = 0; i < 12; ++i) x.mx[i].init(), x.my[i].init();
    x.ic_Z.reset();
    for (int i = 0; i < 8; ++i) x.last_Z[i] = item.Z, x.last_intensity[i] = item.intensity;
    x.ic_intensity.reset();
    x.ic_scan_angle.reset();
    x.ic_psid.reset();
    x.m_gps_multi.reset();
    x.m_gps_0diff.reset();
    x.ic_gps.reset();
    x.g_last = x.g_next = 0;
    for (int i = 0; i < 4; ++i) x.last_gps_diff[i] = x.extreme[i] = 0, x.last_gps[i] = 0;
    x.last_gps[0] = item.gps;
    x.last = item;
    x.last.gps_change = false;
    x.unused = false;
    // the lazily created models (returns, classification, flags, user data) are reset on first
    // use in a chunk; a context re-created within one chunk cannot happen (unused is per chunk)
    ++epoch_of_context[c];
  }
  uint32_t epoch_of_context[4] = {1, 1, 1, 1};

  void initChunk(const P14& first) {
    for (auto& c : ctx)
      if (c) c->unused = true;
    current = first.channel;
    initContext(current, first);
  }

  LAZ_INLINE void readGps(ArithDecoder& d, P14Context& x) {
    for (int guard = 0; guard <= 4; ++guard) {
      uint32_t& last = x.g_last;
      if (x.last_gps_diff[last] == 0) {
        const int32_t multi = int32_t(d.decodeSymbol(x.m_gps_0diff));
        if (multi == 0) {
          x.last_gps_diff[last] = x.ic_gps.decompress(d, 0, 0);
          x.last_gps[last] += uint64_t(int64_t(x.last_gps_diff[last]));
          x.extreme[last] = 0;
        } else if (multi == 1) {
          newSequence(d, x);
        } else {
          last = (last + uint32_t(multi) - 1) & 3;
          continue;
        }
      } else {
        int32_t multi = int32_t(d.decodeSymbol(x.m_gps_multi));
        if (multi == 1) {
          x.last_gps[last] += uint64_t(int64_t(x.ic_gps.decompress(d, x.last_gps_diff[last], 1)));
          x.extreme[last] = 0;
        } else if (multi < kCodeFull) {
          int32_t gd;
          const uint32_t ld = uint32_t(x.last_gps_diff[last]);
          if (multi == 0) {
            gd = x.ic_gps.decompress(d, 0, 7);
            if (++x.extreme[last] > 3) x.last_gps_diff[last] = gd, x.extreme[last] = 0;
          } else if (multi < kGpsMulti) {
            gd = x.ic_gps.decompress(d, int32_t(uint32_t(multi) * ld), multi < 10 ? 2 : 3);
          } else if (multi == kGpsMulti) {
            gd = x.ic_gps.decompress(d, int32_t(uint32_t(kGpsMulti) * ld), 4);
            if (++x.extreme[last] > 3) x.last_gps_diff[last] = gd, x.extreme[last] = 0;
          } else {
            multi = kGpsMulti - multi;
            if (multi > kGpsMultiMinus) {
              gd = x.ic_gps.decompress(d, int32_t(uint32_t(multi) * ld), 5);
            } else {
              gd = x.ic_gps.decompress(d, int32_t(uint32_t(kGpsMultiMinus) * ld), 6);
              if (++x.extreme[last] > 3) x.last_gps_diff[last] = gd, x.extreme[last] = 0;
            }
          }
          x.last_gps[last] += uint64_t(int64_t(gd));
        } else if (multi == kCodeFull) {
          newSequence(d, x);
        } else {
          last = (last + uint32_t(multi - kCodeFull)) & 3;
          continue;
        }
      }
      break;
    }
  }
  LAZ_INLINE void newSequence(ArithDecoder& d, P14Context& x) {
    x.g_next = (x.g_next + 1) & 3;
    const uint64_t hi = uint32_t(x.ic_gps.decompress(d, int32_t(uint32_t(x.last_gps[x.g_last] >> 32)), 8));
    x.last_gps[x.g_next] = (hi << 32) | d.readInt();
    x.g_last = x.g_next;
    x.last_gps_diff[x.g_last] = 0;
    x.extreme[x.g_last] = 0;
  }

  /// Decodes one point into item (30 bytes); returns the scanner channel context. mid(context)
  /// runs once the context is known (after the channel/returns/XY layer): the other items'
  /// layers are independent streams, and decoding them between the POINT14 layers lets the CPU
  /// overlap their latency chains.
  template <class Mid>
  LAZ_INLINE uint32_t read(uint8_t* item, Mid&& mid) {
    using S0 = std::integral_constant<int, 0>;
    using S1 = std::integral_constant<int, 1>;
    using S2 = std::integral_constant<int, 2>;
    using S3 = std::integral_constant<int, 3>;
    using S4 = std::integral_constant<int, 4>;
    using S5 = std::integral_constant<int, 5>;
    using S6 = std::integral_constant<int, 6>;
    using S7 = std::integral_constant<int, 7>;
    P14* last = &ctx[current]->last;
    int32_t lpr = (last->ret == 1 ? 1 : 0) + (last->ret >= last->nret ? 2 : 0) + (last->gps_change ? 4 : 0);
    ArithDecoder d = dec[kChannelReturnsXY];  // a local: kept in registers
    const uint32_t changed_values = d.decodeSymbol(ctx[current]->m_changed[lpr]);
    if (changed_values & (1 << 6)) {
      const uint32_t diff = d.decodeSymbol(ctx[current]->m_channel);
      const uint32_t channel = (current + diff + 1) % 4;
      if (!ctx[channel] || ctx[channel]->unused) {
        const P14 copy = *last;
        initContext(channel, copy);
      }
      current = channel;
      last = &ctx[current]->last;
      last->channel = uint8_t(channel);
    }
    P14Context& x = *ctx[current];
    mid(S0(), current);
    const uint32_t ep = epoch_of_context[current];
    const bool point_source_change = changed_values & (1 << 5);
    const bool gps_time_change = changed_values & (1 << 4);
    const bool scan_angle_change = changed_values & (1 << 3);
    const uint32_t last_n = last->nret, last_r = last->ret;
    uint32_t n, r;
    if (changed_values & (1 << 2)) {
      n = d.decodeSymbol(lazyModel(x.m_nret[last_n], 16, ep));
      last->nret = uint8_t(n);
    } else {
      n = last_n;
    }
    switch (changed_values & 3) {
      case 0:
        r = last_r;
        break;
      case 1:
        r = (last_r + 1) % 16;
        break;
      case 2:
        r = (last_r + 15) % 16;
        break;
      default:
        if (gps_time_change) {
          r = d.decodeSymbol(lazyModel(x.m_rn[last_r], 16, ep));
        } else {
          const uint32_t sym = d.decodeSymbol(x.m_rn_gps_same);
          r = (last_r + sym + 2) % 16;
        }
        break;
    }
    last->ret = uint8_t(r);
    mid(S1(), current);
    const uint32_t m = kReturnMap6[n][r];
    const uint32_t l = kReturnLevel8[n][r];
    const uint32_t cpr = (r == 1 ? 1 : 0) + (r >= n ? 2 : 0);
    const uint32_t mi = (m << 1) | (gps_time_change ? 1 : 0);
    int32_t diff = x.ic_dX.decompress(d, x.mx[mi].get(), n == 1);
    last->X = int32_t(uint32_t(last->X) + uint32_t(diff));
    x.mx[mi].add(diff);
    mid(S2(), current);
    uint32_t k_bits = x.ic_dX.k;
    diff = x.ic_dY.decompress(d, x.my[mi].get(), (n == 1) + (k_bits < 20 ? zeroBit0(k_bits) : 20));
    last->Y = int32_t(uint32_t(last->Y) + uint32_t(diff));
    x.my[mi].add(diff);
    dec[kChannelReturnsXY] = d;
    mid(S3(), current);
    if (changed[kZ]) {
      k_bits = (x.ic_dX.k + x.ic_dY.k) / 2;
      ArithDecoder dz = dec[kZ];
      last->Z = x.ic_Z.decompress(dz, x.last_Z[l], (n == 1) + (k_bits < 18 ? zeroBit0(k_bits) : 18));
      dec[kZ] = dz;
      x.last_Z[l] = last->Z;
    }
    mid(S4(), current);
    if (changed[kClass]) {
      const uint32_t ccc = ((last->classification & 0x1F) << 1) + (cpr == 3 ? 1 : 0);
      SymbolModel& mc = lazyModel(x.m_class[ccc], 256, ep);
      ArithDecoder dc = dec[kClass];
      last->classification = uint8_t(dc.decodeSymbol(mc));
      dec[kClass] = dc;
    }
    if (changed[kFlags]) {
      const uint32_t last_flags = (last->eofl << 5) | (last->sdf << 4) | last->class_flags;
      SymbolModel& mf = lazyModel(x.m_flags[last_flags], 64, ep);
      ArithDecoder df = dec[kFlags];
      const uint32_t flags = df.decodeSymbol(mf);
      dec[kFlags] = df;
      last->eofl = (flags >> 5) & 1;
      last->sdf = (flags >> 4) & 1;
      last->class_flags = flags & 15;
    }
    mid(S5(), current);
    if (changed[kIntensity]) {
      const uint32_t ii = (cpr << 1) | (gps_time_change ? 1 : 0);
      ArithDecoder di = dec[kIntensity];
      const uint16_t v = uint16_t(x.ic_intensity.decompress(di, x.last_intensity[ii], cpr));
      dec[kIntensity] = di;
      x.last_intensity[ii] = v;
      last->intensity = v;
    }
    mid(S6(), current);
    if (changed[kScanAngle] && scan_angle_change) {
      ArithDecoder da = dec[kScanAngle];
      last->scan_angle = int16_t(uint16_t(x.ic_scan_angle.decompress(da, last->scan_angle, gps_time_change)));
      dec[kScanAngle] = da;
    }
    if (changed[kUserData]) {
      SymbolModel& mu = lazyModel(x.m_user[last->user_data / 4], 256, ep);
      ArithDecoder du = dec[kUserData];
      last->user_data = uint8_t(du.decodeSymbol(mu));
      dec[kUserData] = du;
    }
    if (changed[kPointSource] && point_source_change) {
      ArithDecoder dp = dec[kPointSource];
      last->psid = uint16_t(x.ic_psid.decompress(dp, last->psid, 0));
      dec[kPointSource] = dp;
    }
    if (changed[kGpsTime] && gps_time_change) {
      ArithDecoder dg = dec[kGpsTime];
      readGps(dg, x);
      dec[kGpsTime] = dg;
      last->gps = x.last_gps[x.g_last];
    }
    storeP14(*last, item);
    last->gps_change = gps_time_change;
    mid(S7(), current);
    return current;
  }
};

struct RgbContext {
  bool unused = true;
  bool created = false;
  uint16_t last[4];
  RgbModels rgb;
  SymbolModel m_nir_used, m_nir[2];
};

struct Rgb14V3 {
  bool nir = false;
  ArithDecoder dec_rgb, dec_nir;
  bool changed_rgb = false, changed_nir = false;
  RgbContext ctx[4];
  uint32_t current = 0;
  void initContext(uint32_t c, const uint16_t* item) {
    RgbContext& x = ctx[c];
    if (!x.created) {
      x.rgb.create();
      x.m_nir_used.create(4);
      x.m_nir[0].create(256);
      x.m_nir[1].create(256);
      x.created = true;
    }
    x.rgb.reset();
    x.m_nir_used.reset();
    x.m_nir[0].reset();
    x.m_nir[1].reset();
    std::memcpy(x.last, item, 8);
    x.unused = false;
  }
  void initChunk(const uint8_t* item, uint32_t context) {
    for (auto& c : ctx) c.unused = true;
    uint16_t v[4] = {ld16(item), ld16(item + 2), ld16(item + 4), uint16_t(nir ? ld16(item + 6) : 0)};
    current = context;
    initContext(current, v);
  }
  /// One point's RGB decode spread over the POINT14 layers (Point14V3::read calls the steps
  /// between its layers): the RGB layer is its own stream, so its chain of up to 7 symbols then
  /// runs alongside the POINT14 chains instead of after them. The symbols are decoded in the
  /// same order as in RgbModels::read.
  struct Step {
    uint16_t* last;
    RgbContext* x;
    uint8_t* item;
    ArithDecoder d;
    uint32_t sym, c0, c1, c2;
    int32_t diff;
  };
  LAZ_INLINE void begin(Step& st, uint8_t* item, uint32_t context) {
    uint16_t* last = ctx[current].last;  // see read() for the channel switch
    if (context != current) {
      current = context;
      if (ctx[current].unused) {
        uint16_t copy[4];
        std::memcpy(copy, last, 8);
        initContext(current, copy);
        last = ctx[current].last;
      }
    }
    st.last = last;
    st.x = &ctx[current];
    st.item = item;
    st.sym = st.c0 = st.c1 = st.c2 = 0;  // each is set before use; this keeps -Wmaybe-uninitialized quiet
    st.diff = 0;
    if (changed_rgb) {
      st.d = dec_rgb;
      st.sym = st.d.decodeSymbol(st.x->rgb.m_used);
    }
  }
  template <int S>
  LAZ_INLINE void step(Step& st) {
    if (!changed_rgb) return;
    const uint16_t* last = st.last;
    SymbolModel* md = st.x->rgb.m_diff;
    const uint32_t sym = st.sym;
    ArithDecoder& d = st.d;
    if (S == 1) {
      st.c0 = (sym & 1) ? u8Fold(int32_t(d.decodeSymbol(md[0])) + (last[0] & 255)) : (last[0] & 0xFF);
    } else if (S == 2) {
      if (sym & 2)
        st.c0 |= uint32_t(u8Fold(int32_t(d.decodeSymbol(md[1])) + (last[0] >> 8))) << 8;
      else
        st.c0 |= last[0] & 0xFF00;
    } else if (S == 3) {
      if (sym & 64) {
        st.diff = int32_t(st.c0 & 0xFF) - (last[0] & 0xFF);
        if (sym & 4)
          st.c1 = u8Fold(int32_t(d.decodeSymbol(md[2])) + u8Clamp(st.diff + (last[1] & 255)));
        else
          st.c1 = last[1] & 0xFF;
      }
    } else if (S == 4) {
      if (sym & 64) {
        if (sym & 16) {
          const int32_t df = (st.diff + (int32_t(st.c1 & 0xFF) - (last[1] & 0xFF))) / 2;
          st.c2 = u8Fold(int32_t(d.decodeSymbol(md[4])) + u8Clamp(df + (last[2] & 255)));
        } else {
          st.c2 = last[2] & 0xFF;
        }
      }
    } else if (S == 5) {
      if (sym & 64) {
        st.diff = int32_t(st.c0 >> 8) - (last[0] >> 8);
        if (sym & 8)
          st.c1 |= uint32_t(u8Fold(int32_t(d.decodeSymbol(md[3])) + u8Clamp(st.diff + (last[1] >> 8)))) << 8;
        else
          st.c1 |= last[1] & 0xFF00;
      }
    } else if (S == 6) {
      if (sym & 64) {
        if (sym & 32) {
          const int32_t df = (st.diff + (int32_t(st.c1 >> 8) - (last[1] >> 8))) / 2;
          st.c2 |= uint32_t(u8Fold(int32_t(d.decodeSymbol(md[5])) + u8Clamp(df + (last[2] >> 8)))) << 8;
        } else {
          st.c2 |= last[2] & 0xFF00;
        }
      }
    }
  }
  LAZ_INLINE void finish(Step& st) {
    uint16_t* last = st.last;
    uint8_t* item = st.item;
    if (changed_rgb) {
      if (!(st.sym & 64)) st.c1 = st.c2 = st.c0;
      last[0] = uint16_t(st.c0);
      last[1] = uint16_t(st.c1);
      last[2] = uint16_t(st.c2);
      dec_rgb = st.d;
    }
    st16(item, last[0]);
    st16(item + 2, last[1]);
    st16(item + 4, last[2]);
    if (nir) readNir(*st.x, last, item);
  }
  void readNir(RgbContext& x, uint16_t* last, uint8_t* item) {
    if (changed_nir) {
      ArithDecoder dec_nir = this->dec_nir;
      const uint32_t sym = dec_nir.decodeSymbol(x.m_nir_used);
      uint16_t v;
      if (sym & 1)
        v = u8Fold(int32_t(dec_nir.decodeSymbol(x.m_nir[0])) + (last[3] & 255));
      else
        v = last[3] & 0xFF;
      if (sym & 2)
        v |= uint16_t(u8Fold(int32_t(dec_nir.decodeSymbol(x.m_nir[1])) + (last[3] >> 8)) << 8);
      else
        v |= last[3] & 0xFF00;
      last[3] = v;
      this->dec_nir = dec_nir;
    }
    st16(item + 6, last[3]);
  }

  LAZ_INLINE void read(uint8_t* item, uint32_t context) {
    // [LZ §6.2] on a switch to a scanner channel already seen in this chunk, the models are the
    // new channel's but the prediction ("last") stays the previous channel's (as LASzip does)
    uint16_t* last = ctx[current].last;
    if (context != current) {
      current = context;
      if (ctx[current].unused) {
        uint16_t copy[4];
        std::memcpy(copy, last, 8);
        initContext(current, copy);
        last = ctx[current].last;
      }
    }
    RgbContext& x = ctx[current];
    if (changed_rgb) {
      ArithDecoder d = dec_rgb;
      x.rgb.read(d, last, item);
      dec_rgb = d;
    } else {
      st16(item, last[0]);
      st16(item + 2, last[1]);
      st16(item + 4, last[2]);
    }
    if (!nir) return;
    if (changed_nir) {
      ArithDecoder dec_nir = this->dec_nir;
      const uint32_t sym = dec_nir.decodeSymbol(x.m_nir_used);
      uint16_t v;
      if (sym & 1)
        v = u8Fold(int32_t(dec_nir.decodeSymbol(x.m_nir[0])) + (last[3] & 255));
      else
        v = last[3] & 0xFF;
      if (sym & 2)
        v |= uint16_t(u8Fold(int32_t(dec_nir.decodeSymbol(x.m_nir[1])) + (last[3] >> 8)) << 8);
      else
        v |= last[3] & 0xFF00;
      last[3] = v;
      this->dec_nir = dec_nir;
    }
    st16(item + 6, last[3]);
  }
};

struct Byte14Context {
  bool unused = true;
  std::vector<uint8_t> last;
  std::vector<SymbolModel> m;
};

struct Byte14V3 {
  uint32_t n = 0;
  std::vector<ArithDecoder> dec;
  std::vector<uint8_t> changed;
  Byte14Context ctx[4];
  uint32_t current = 0;
  void setup(uint32_t count) {
    n = count;
    dec.assign(n, ArithDecoder());
    changed.assign(n, 0);
  }
  void initContext(uint32_t c, const uint8_t* item) {
    Byte14Context& x = ctx[c];
    if (x.m.empty()) {
      x.m.assign(n, SymbolModel());
      for (auto& m : x.m) m.create(256);
      x.last.assign(n, 0);
    }
    for (auto& m : x.m) m.reset();
    std::memcpy(x.last.data(), item, n);
    x.unused = false;
  }
  void initChunk(const uint8_t* item, uint32_t context) {
    for (auto& c : ctx) c.unused = true;
    current = context;
    initContext(current, item);
  }
  LAZ_INLINE void read(uint8_t* item, uint32_t context) {
    uint8_t* last = ctx[current].last.data();  // see Rgb14V3::read for the channel switch
    if (context != current) {
      current = context;
      if (ctx[current].unused) {
        std::vector<uint8_t> copy(last, last + n);
        initContext(current, copy.data());
        last = ctx[current].last.data();
      }
    }
    Byte14Context& x = ctx[current];
    for (uint32_t i = 0; i < n; ++i) {
      if (changed[i]) {
        ArithDecoder d = dec[i];
        last[i] = u8Fold(int32_t(last[i]) + int32_t(d.decodeSymbol(x.m[i])));
        dec[i] = d;
      }
      item[i] = last[i];
    }
  }
};

// ---------------------------------------------------------------------------------------------
// file access

class FileStream : public ByteRefill {
 public:
  FileStream(const std::string& path) : path_(path) {
    f_ = std::fopen(path.c_str(), "rb");
    if (!f_) throw FileError(path, "cannot open");
    if (std::fseek(f_, 0, SEEK_END) != 0) throw FileError(path, "cannot seek");
    const long sz = std::ftell(f_);
    if (sz < 0) throw FileError(path, "cannot tell the file size");
    size_ = uint64_t(sz);
    buf_.resize(1 << 16);
  }
  ~FileStream() override {
    if (f_) std::fclose(f_);
  }
  uint64_t size() const { return size_; }
  /// Limits reads to [.., limit): past it the decoder gets a few zeros, then an error.
  void setLimit(uint64_t limit) { limit_ = std::min(limit, size_); }
  void seek(uint64_t pos) {
    pos_ = pos;
    p_ = e_ = buf_.data();
    buf_pos_ = pos;
    overrun_ = 0;
  }
  /// File offset of the next unread byte when the decoder's cursor is at p.
  uint64_t tell(const uint8_t* p) const {
    if (p < buf_.data() || p > buf_.data() + buf_.size()) return limit_;  // in the zero padding
    return buf_pos_ + uint64_t(p - buf_.data());
  }
  uint64_t tell() const { return tell(p_); }
  const uint8_t*& cursor() { return p_; }
  const uint8_t*& cursorEnd() { return e_; }
  /// Reads n bytes at the cursor (throws when they run past the limit).
  void read(uint8_t* dst, size_t n, const char* what) {
    while (n) {
      if (p_ == e_) fill(what);
      const size_t k = std::min(n, size_t(e_ - p_));
      std::memcpy(dst, p_, k);
      p_ += k;
      dst += k;
      n -= k;
    }
  }
  void refill(const uint8_t*& p, const uint8_t*& e) override {
    p_ = p;
    e_ = e;
    if (tell(p_) >= limit_) {
      // the arithmetic decoder may look a few bytes ahead; more than that means truncation
      if (++overrun_ > 2) throw FileError(path_, std::string("point data ends inside ") + context_ + " (truncated file?)");
      p = kZeros;
      e = kZeros + 4;
      return;
    }
    fill(context_.c_str());
    p = p_;
    e = e_;
  }
  void setContext(const std::string& what) { context_ = what; }
  /// Reads n bytes at absolute offset pos (for the chunk table and its offset).
  void readAt(uint64_t pos, uint8_t* dst, size_t n) {
    if (pos > size_ || n > size_ - pos) throw FileError(path_, "read past the end of the file");
    if (std::fseek(f_, long(pos), SEEK_SET) != 0 || std::fread(dst, 1, n, f_) != n)
      throw FileError(path_, "read error");
    seek(pos_);  // invalidate the buffer
  }

 private:
  void fill(const char* what) {
    const uint64_t pos = tell(p_);
    if (pos >= limit_) throw FileError(path_, std::string("point data ends inside ") + what + " (truncated file?)");
    const size_t want = size_t(std::min<uint64_t>(buf_.size(), limit_ - pos));
    if (std::fseek(f_, long(pos), SEEK_SET) != 0) throw FileError(path_, "cannot seek");
    const size_t got = std::fread(buf_.data(), 1, want, f_);
    if (got == 0) throw FileError(path_, std::string("read error inside ") + what);
    buf_pos_ = pos;
    p_ = buf_.data();
    e_ = p_ + got;
    pos_ = pos;
  }

  std::string path_;
  std::FILE* f_ = nullptr;
  uint64_t size_ = 0, limit_ = 0, pos_ = 0, buf_pos_ = 0;
  std::vector<uint8_t> buf_;
  const uint8_t* p_ = nullptr;
  const uint8_t* e_ = nullptr;
  int overrun_ = 0;
  std::string context_ = "a chunk";
};

enum ItemType : uint16_t { kByte = 0, kPoint10 = 6, kGps11 = 7, kRgb12 = 8, kWave13 = 9, kPoint14 = 10,
                           kRgb14 = 11, kRgbNir14 = 12, kWave14 = 13, kByte14 = 14 };

constexpr uint32_t kMaxExtraBytes = 1024;

std::string itemName(uint16_t t) {
  switch (t) {
    case kByte: return "BYTE";
    case kPoint10: return "POINT10";
    case kGps11: return "GPSTIME11";
    case kRgb12: return "RGB12";
    case kWave13: return "WAVEPACKET13";
    case kPoint14: return "POINT14";
    case kRgb14: return "RGB14";
    case kRgbNir14: return "RGBNIR14";
    case kWave14: return "WAVEPACKET14";
    case kByte14: return "BYTE14";
    default: return "type " + std::to_string(t);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct LazState {
  std::string path;
  LazInfo info;
  std::unique_ptr<FileStream> file;
  uint16_t compressor = 2;
  uint32_t chunk_size = 50000;
  bool layered = false;
  bool has_gps = false, has_rgb = false, has_nir = false;
  uint32_t extra = 0;
  uint32_t base_len = 0;  // bytes of the point item(s) before the extra bytes
  // chunk table ([LZ §3]); empty when missing (then chunks are walked one after another)
  std::vector<uint64_t> chunk_starts;  // number_chunks + 1 entries when present
  std::vector<uint64_t> chunk_counts;  // variable chunking: points per chunk
  bool have_table = false;
  uint64_t next_chunk_pos = 0;  // when walking without a table
  // progress
  uint64_t points_done = 0;
  uint64_t chunk_index = 0;
  uint64_t chunk_left = 0;  // points still to decode in the current chunk (after its first)
  uint32_t epoch = 0;
  // v2
  ArithDecoder dec;
  Point10V2 p10;
  GpsTime11V2 gps;
  Rgb12V2 rgb;
  ByteV2 bytes;
  // v3
  Point14V3 p14;
  Rgb14V3 rgb14;
  Byte14V3 bytes14;
  std::vector<uint8_t> layer_buf;
  uint32_t context = 0;

  [[noreturn]] void fail(const std::string& problem) const { throw FileError(path, problem); }

  void parseVlr();
  void readChunkTable();
  void startChunk(uint8_t* first_record);
  template <bool GPS, bool RGB, bool EXTRA>
  void runV2(uint8_t* out, size_t count);
  template <bool RGB, bool NIR, bool EXTRA>
  void runV3(uint8_t* out, size_t count);
  void run(uint8_t* out, size_t count);
};

void LazState::parseVlr() {
  // [LZ §1] U16 compressor, U16 coder, U8 major, U8 minor, U16 revision, U32 options,
  // U32 chunk size, I64 number of special EVLRs, I64 offset of special EVLRs, U16 item count,
  // item count x (U16 type, U16 size, U16 version).
  const std::vector<uint8_t>& v = info.laszip_vlr;
  if (v.size() < 34) fail("LASzip VLR is " + std::to_string(v.size()) + " bytes, shorter than its 34-byte header");
  compressor = ld16(v.data());
  const uint16_t coder = ld16(v.data() + 2);
  chunk_size = ld32(v.data() + 12);
  const uint16_t num_items = ld16(v.data() + 32);
  if (compressor == 0) fail("LASzip VLR says the points are not compressed (compressor 0)");
  if (compressor > 3) fail("LASzip compressor " + std::to_string(compressor) + " is unknown (supported: 1, 2, 3)");
  if (coder != 0) fail("LASzip coder " + std::to_string(coder) + " is unknown (only 0, arithmetic)");
  if (num_items == 0 || num_items > 16)
    fail("LASzip VLR claims " + std::to_string(num_items) + " items (expected 1 to 16)");
  if (v.size() < 34 + size_t(num_items) * 6)
    fail("LASzip VLR claims " + std::to_string(num_items) + " items but holds only " + std::to_string((v.size() - 34) / 6));
  if (compressor != 1 && chunk_size == 0) fail("LASzip VLR chunk size is 0");
  if (compressor == 1) chunk_size = 0xFFFFFFFFu;  // one stream, no chunk table
  layered = compressor == 3;

  const int fmt = info.point_format;
  const bool fmt14 = fmt >= 6;
  if (!(fmt >= 0 && fmt <= 3) && !(fmt >= 6 && fmt <= 8))
    fail("LAZ point format " + std::to_string(fmt) + " is not supported (supported: 0-3, 6-8)");
  has_gps = fmt == 1 || fmt == 3 || fmt14;
  has_rgb = fmt == 2 || fmt == 3 || fmt == 7 || fmt == 8;
  has_nir = fmt == 8;
  base_len = fmt14 ? 30u : 20u;
  if (fmt == 1 || fmt == 3) base_len += 8;
  if (has_rgb) base_len += has_nir ? 8 : 6;
  if (info.record_length < base_len)
    fail("record length " + std::to_string(info.record_length) + " is shorter than point format " + std::to_string(fmt) +
         " needs (" + std::to_string(base_len) + ")");
  extra = info.record_length - base_len;
  if (extra > kMaxExtraBytes)
    fail("record has " + std::to_string(extra) + " extra bytes (at most " + std::to_string(kMaxExtraBytes) + " supported)");
  if (fmt14 && compressor != 3)
    fail("point format " + std::to_string(fmt) + " needs the layered LASzip compressor (3), VLR says " +
         std::to_string(compressor));
  if (!fmt14 && compressor == 3)
    fail("point format " + std::to_string(fmt) + " with the layered LASzip compressor (3) is not supported");

  // expected items ([LZ §5], [LZ §6]), with their sizes and versions
  struct Want { uint16_t type, size, version; };
  std::vector<Want> want;
  if (!fmt14) {
    want.push_back({kPoint10, 20, 2});
    if (has_gps) want.push_back({kGps11, 8, 2});
    if (has_rgb) want.push_back({kRgb12, 6, 2});
    if (extra) want.push_back({kByte, uint16_t(extra), 2});
  } else {
    want.push_back({kPoint14, 30, 3});
    if (has_rgb) want.push_back(has_nir ? Want{kRgbNir14, 8, 3} : Want{kRgb14, 6, 3});
    if (extra) want.push_back({kByte14, uint16_t(extra), 3});
  }
  uint64_t total = 0;
  for (uint16_t i = 0; i < num_items; ++i) total += ld16(v.data() + 34 + 6 * i + 2);
  if (total != info.record_length)
    fail("LASzip VLR items add up to " + std::to_string(total) + " bytes per point, the header says " +
         std::to_string(info.record_length));
  if (num_items != want.size())
    fail("LASzip VLR lists " + std::to_string(num_items) + " items, point format " + std::to_string(fmt) + " with " +
         std::to_string(extra) + " extra bytes needs " + std::to_string(want.size()));
  for (uint16_t i = 0; i < num_items; ++i) {
    const uint16_t type = ld16(v.data() + 34 + 6 * i), size = ld16(v.data() + 36 + 6 * i),
                   version = ld16(v.data() + 38 + 6 * i);
    const Want& w = want[i];
    if (type != w.type || size != w.size)
      fail("LASzip item " + std::to_string(i) + " is " + itemName(type) + " of " + std::to_string(size) +
           " bytes, expected " + itemName(w.type) + " of " + std::to_string(w.size));
    if (version != w.version)
      fail("LASzip item " + itemName(type) + " version " + std::to_string(version) + " is not supported (only " +
           std::to_string(w.version) + ")");
  }
  if (extra) {
    if (layered)
      bytes14.setup(extra);
    else
      bytes.setup(extra);
  }
  rgb14.nir = has_nir;
}

void LazState::readChunkTable() {
  // [LZ §2] I64 offset of the chunk table at the start of the point data
  const uint64_t fsize = file->size();
  const uint64_t chunks_start = info.offset_to_points + 8;
  uint8_t b8[8];
  file->readAt(info.offset_to_points, b8, 8);
  int64_t table_pos = int64_t(ld64(b8));
  if (table_pos == -1 && fsize >= chunks_start + 8) {
    // a streaming writer puts the offset into the last 8 bytes of the file
    file->readAt(fsize - 8, b8, 8);
    table_pos = int64_t(ld64(b8));
    if (table_pos < int64_t(chunks_start) || uint64_t(table_pos) > fsize - 8) table_pos = 0;
  }
  if (table_pos == 0 || table_pos == -1 || uint64_t(table_pos) == info.offset_to_points) {
    // the writer never wrote a chunk table: walk the chunks one after another
    if (!layered && chunk_size == 0xFFFFFFFFu)
      fail("LAZ file has no chunk table and uses variable-size chunks, so its chunks cannot be found");
    have_table = false;
    next_chunk_pos = chunks_start;
    return;
  }
  if (table_pos < 0 || uint64_t(table_pos) >= fsize || fsize - uint64_t(table_pos) < 8)
    fail("chunk table offset " + std::to_string(table_pos) + " is past the end of the file (" + std::to_string(fsize) +
         " bytes)");
  if (uint64_t(table_pos) < chunks_start)
    fail("chunk table offset " + std::to_string(table_pos) + " is before the point data (" +
         std::to_string(chunks_start) + ")");
  // [LZ §3] U32 version (0), U32 number of chunks, arithmetic-coded entries
  file->readAt(uint64_t(table_pos), b8, 8);
  const uint32_t version = ld32(b8), number = ld32(b8 + 4);
  if (version != 0) fail("chunk table version " + std::to_string(version) + " is unknown (only 0)");
  const bool variable = chunk_size == 0xFFFFFFFFu;
  if (!variable) {
    const uint64_t expect = (info.point_count + chunk_size - 1) / chunk_size;
    if (number != expect)
      fail("chunk table lists " + std::to_string(number) + " chunks, but " + std::to_string(info.point_count) +
           " points in chunks of " + std::to_string(chunk_size) + " make " + std::to_string(expect));
  } else if (number > info.point_count) {
    fail("chunk table lists " + std::to_string(number) + " chunks for only " + std::to_string(info.point_count) +
         " points");
  }
  if (number > uint64_t(table_pos) - chunks_start)
    fail("chunk table lists " + std::to_string(number) + " chunks, more than the point data has bytes");
  const uint64_t avail = fsize - uint64_t(table_pos) - 8;
  const uint64_t want = std::min<uint64_t>(avail, uint64_t(number) * 20 + 64);
  std::vector<uint8_t> tb(size_t(want), 0);
  if (want) file->readAt(uint64_t(table_pos) + 8, tb.data(), tb.size());
  ArithDecoder d;
  d.init(tb.data(), tb.data() + tb.size(), nullptr);
  IntDecoder ic;
  ic.setup(32, 2);
  ic.reset();
  chunk_starts.assign(size_t(number) + 1, 0);
  if (variable) chunk_counts.assign(number, 0);
  chunk_starts[0] = chunks_start;
  int32_t prev_count = 0, prev_size = 0;
  uint64_t sum = 0;
  for (uint32_t i = 0; i < number; ++i) {
    if (variable) {
      prev_count = ic.decompress(d, prev_count, 0);
      if (prev_count <= 0)
        fail("chunk table gives chunk " + std::to_string(i) + " " + std::to_string(prev_count) + " points");
      chunk_counts[i] = uint32_t(prev_count);
      sum += uint32_t(prev_count);
    }
    prev_size = ic.decompress(d, prev_size, 1);
    if (prev_size <= 0)
      fail("chunk table gives chunk " + std::to_string(i) + " a size of " + std::to_string(prev_size) + " bytes");
    chunk_starts[i + 1] = chunk_starts[i] + uint32_t(prev_size);
    if (chunk_starts[i + 1] > uint64_t(table_pos))
      fail("chunk table: chunk " + std::to_string(i) + " ends at " + std::to_string(chunk_starts[i + 1]) +
           ", past the start of the chunk table (" + std::to_string(table_pos) + ")");
  }
  if (variable && sum != info.point_count)
    fail("chunk table point counts sum to " + std::to_string(sum) + ", the header says " +
         std::to_string(info.point_count) + " points");
  have_table = true;
}

void LazState::startChunk(uint8_t* first) {
  // points in this chunk
  const uint64_t remaining = info.point_count - points_done;
  uint64_t count;
  uint64_t pos;
  if (have_table) {
    if (chunk_index + 1 >= chunk_starts.size())
      fail("chunk table has " + std::to_string(chunk_starts.size() - 1) + " chunks, the points need more");
    pos = chunk_starts[chunk_index];
    count = chunk_counts.empty() ? std::min<uint64_t>(chunk_size, remaining) : chunk_counts[chunk_index];
    file->setLimit(info.end);
  } else {
    pos = next_chunk_pos;
    count = std::min<uint64_t>(chunk_size, remaining);
    file->setLimit(info.end);
  }
  if (count > remaining) count = remaining;
  file->seek(pos);
  const std::string what = "chunk " + std::to_string(chunk_index);
  file->setContext(what);
  // [LZ §2] the first point of every chunk is stored raw
  file->read(first, info.record_length, what.c_str());
  ++epoch;
  if (!layered) {
    p10.init(first, epoch);
    if (has_gps) gps.init(first + 20);
    if (has_rgb) rgb.init(first + (has_gps ? 28 : 20));
    if (extra) bytes.init(first + base_len);
    // even a one-point chunk carries an (empty) arithmetic stream
    dec.init(file->cursor(), file->cursorEnd(), file.get());
  } else {
    // [LZ §6] U32 point count, then the byte count of every layer, then the layers
    uint8_t b4[4];
    file->read(b4, 4, what.c_str());
    const uint32_t stored_count = ld32(b4);
    if (!have_table && chunk_size == 0xFFFFFFFFu) count = std::min<uint64_t>(stored_count, remaining);
    if (count == 0) fail(what + " has no points");
    if (stored_count != count)
      fail(what + " holds " + std::to_string(stored_count) + " points, the header and chunk table make it " +
           std::to_string(count));
    const uint32_t nlayers = kNumLayers + (has_rgb ? (has_nir ? 2 : 1) : 0) + extra;
    std::vector<uint8_t> sizes(size_t(nlayers) * 4);
    file->read(sizes.data(), sizes.size(), what.c_str());
    uint64_t total = 0;
    for (uint32_t i = 0; i < nlayers; ++i) total += ld32(sizes.data() + 4 * i);
    const uint64_t here = file->tell();
    if (here > info.end || total > info.end - here)
      fail(what + " layer sizes add up to " + std::to_string(total) + " bytes, past the end of the point data (truncated file?)");
    if (have_table && (here > chunk_starts[chunk_index + 1] || total > chunk_starts[chunk_index + 1] - here))
      fail(what + " layer sizes add up to " + std::to_string(total) + " bytes, more than the chunk table gives it");
    layer_buf.resize(size_t(total) + 1);
    file->read(layer_buf.data(), size_t(total), what.c_str());
    const uint8_t* q = layer_buf.data();
    uint32_t li = 0;
    auto take = [&](ArithDecoder& d, bool& changed) {
      const uint32_t sz = ld32(sizes.data() + 4 * li++);
      changed = sz != 0;
      if (changed) d.init(q, q + sz, nullptr);
      q += sz;
    };
    for (int l = 0; l < kNumLayers; ++l) take(p14.dec[l], p14.changed[l]);
    // the channel/returns/XY layer is always decoded, even when empty
    if (!p14.changed[kChannelReturnsXY]) {
      p14.dec[kChannelReturnsXY].init(q, q, nullptr);
      p14.changed[kChannelReturnsXY] = true;
    }
    if (has_rgb) {
      take(rgb14.dec_rgb, rgb14.changed_rgb);
      if (has_nir) take(rgb14.dec_nir, rgb14.changed_nir);
    }
    for (uint32_t i = 0; i < extra; ++i) {
      bool c;
      take(bytes14.dec[i], c);
      bytes14.changed[i] = c;
    }
    next_chunk_pos = file->tell();
    P14 p;
    parseP14(first, p);
    p14.epoch = epoch;
    p14.initChunk(p);
    context = p14.current;
    if (has_rgb) rgb14.initChunk(first + 30, context);
    if (extra) bytes14.initChunk(first + base_len, context);
  }
  chunk_left = count - 1;
  ++points_done;
  ++chunk_index;
}

template <bool GPS, bool RGB, bool EXTRA>
void LazState::runV2(uint8_t* out, size_t count) {
  const size_t rl = info.record_length;
  const size_t rgb_off = GPS ? 28 : 20;
  ArithDecoder d = dec;  // in registers for the whole run (after an error the decoder is dead)
  for (size_t i = 0; i < count; ++i, out += rl) {
    p10.read(d, out);
    if (GPS) gps.read(d, out + 20);
    if (RGB) rgb.read(d, out + rgb_off);
    if (EXTRA) bytes.read(d, out + base_len);
  }
  dec = d;
}

template <bool RGB, bool NIR, bool EXTRA>
void LazState::runV3(uint8_t* out, size_t count) {
  const size_t rl = info.record_length;
  for (size_t i = 0; i < count; ++i, out += rl) {
    Rgb14V3::Step st;
    p14.read(out, [&](auto stage, uint32_t c) LAZ_LAMBDA_INLINE {
      constexpr int S = decltype(stage)::value;
      if (RGB) {
        if (S == 0) rgb14.begin(st, out + 30, c);
        if (S >= 1 && S <= 6) rgb14.template step<S>(st);
        if (S == 7) rgb14.finish(st);
      }
      if (EXTRA && S == 3) bytes14.read(out + base_len, c);
    });
  }
}

void LazState::run(uint8_t* out, size_t count) {
  if (!layered) {
    const int sel = (has_gps ? 1 : 0) | (has_rgb ? 2 : 0) | (extra ? 4 : 0);
    switch (sel) {
      case 0: runV2<false, false, false>(out, count); break;
      case 1: runV2<true, false, false>(out, count); break;
      case 2: runV2<false, true, false>(out, count); break;
      case 3: runV2<true, true, false>(out, count); break;
      case 4: runV2<false, false, true>(out, count); break;
      case 5: runV2<true, false, true>(out, count); break;
      case 6: runV2<false, true, true>(out, count); break;
      default: runV2<true, true, true>(out, count); break;
    }
    if (!have_table) next_chunk_pos = file->tell(dec.p);
  } else {
    const int sel = (has_rgb ? 1 : 0) | (has_nir ? 2 : 0) | (extra ? 4 : 0);
    switch (sel) {
      case 0: runV3<false, false, false>(out, count); break;
      case 1: runV3<true, false, false>(out, count); break;
      case 3: runV3<true, true, false>(out, count); break;
      case 4: runV3<false, false, true>(out, count); break;
      case 5: runV3<true, false, true>(out, count); break;
      default: runV3<true, true, true>(out, count); break;
    }
  }
}

LazDecoder::LazDecoder(const std::string& path, const LazInfo& info) : s_(new LazState()) {
  LazState& s = *s_;
  s.path = path;
  s.info = info;
  s.file.reset(new FileStream(path));
  const uint64_t fsize = s.file->size();
  if (s.info.end == 0 || s.info.end > fsize) s.info.end = fsize;
  s.parseVlr();
  if (info.point_count == 0) return;
  const uint64_t header_bytes = s.compressor == 1 ? 0 : 8;
  if (info.offset_to_points > s.info.end || s.info.end - info.offset_to_points < header_bytes + info.record_length)
    s.fail("point data (" + std::to_string(info.offset_to_points) + " to " + std::to_string(s.info.end) +
           ") is too short for one compressed chunk");
  if (s.compressor == 1) {
    // pointwise, not chunked: one stream holding every point
    s.chunk_size = 0xFFFFFFFFu;
    s.have_table = false;
    s.next_chunk_pos = info.offset_to_points;
    s.chunk_counts.clear();
    return;
  }
  s.readChunkTable();
}

LazDecoder::~LazDecoder() = default;

size_t LazDecoder::readPoints(uint8_t* out, size_t n) {
  LazState& s = *s_;
  const size_t rl = s.info.record_length;
  size_t done = 0;
  while (done < n && s.points_done < s.info.point_count) {
    if (s.chunk_left == 0) {
      if (s.compressor == 1 && s.chunk_index > 0) s.fail("pointwise stream ended early");
      if (s.compressor == 1) {
        // single stream: treat as one chunk of every point
        s.file->setLimit(s.info.end);
        s.file->seek(s.next_chunk_pos);
        s.file->setContext("the point stream");
        s.file->read(out + done * rl, rl, "the point stream");
        ++s.epoch;
        s.p10.init(out + done * rl, s.epoch);
        if (s.has_gps) s.gps.init(out + done * rl + 20);
        if (s.has_rgb) s.rgb.init(out + done * rl + (s.has_gps ? 28 : 20));
        if (s.extra) s.bytes.init(out + done * rl + s.base_len);
        s.dec.init(s.file->cursor(), s.file->cursorEnd(), s.file.get());
        s.chunk_left = s.info.point_count - 1;
        ++s.points_done;
        ++s.chunk_index;
      } else {
        s.startChunk(out + done * rl);
      }
      ++done;
      continue;
    }
    const size_t k = size_t(std::min<uint64_t>(n - done, s.chunk_left));
    s.run(out + done * rl, k);
    done += k;
    s.chunk_left -= k;
    s.points_done += k;
  }
  return done;
}

}  // namespace terramap::io::detail
