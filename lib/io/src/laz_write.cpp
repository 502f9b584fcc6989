// A LASzip (LAZ) encoder for tests and fixtures: point formats 0-3 (compressor 2, items POINT10,
// GPSTIME11, RGB12, BYTE version 2) and 6-8 (compressor 3, items POINT14, RGB14, RGBNIR14, BYTE14
// version 3), fixed or variable chunk sizes, with the chunk table. Written from the LASzip format
// description (see laz.cpp for the section list); it shares no code with the decoder on purpose,
// so that "laz-perf decodes what we wrote" checks the model logic independently of laz.cpp.
//
// Built with -DTERRAMAP_LAZ_WRITE_MAIN it is also a command-line tool (scripts/laz-fixtures):
//   laz-write OUT.laz FORMAT RECORD_LENGTH LAS_MINOR fixed:N|var:N1,N2,... OFFX OFFY OFFZ < records
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "laz.hpp"
#include "terramap/core/error.hpp"

namespace terramap::io::detail {

namespace {

constexpr uint32_t kMin = 0x01000000u, kMax = 0xFFFFFFFFu;

struct EModel {  // adaptive symbol model, encoder flavour (no decoder table)
  uint32_t n = 0, total = 0, cycle = 0, until = 0;
  bool live = false;  // lazily created models: used in this chunk
  std::vector<uint32_t> dist, count;
  void create(uint32_t symbols) {
    n = symbols;
    dist.assign(n, 0);
    count.assign(n, 1);
  }
  void reset() {
    total = 0;
    cycle = n;
    std::fill(count.begin(), count.end(), 1u);
    update();
    until = cycle = (n + 6) >> 1;
  }
  void update() {
    if ((total += cycle) > (1u << 15)) {
      total = 0;
      for (uint32_t k = 0; k < n; ++k) total += (count[k] = (count[k] + 1) >> 1);
    }
    uint32_t sum = 0;
    const uint32_t scale = 0x80000000u / total;
    for (uint32_t k = 0; k < n; ++k) {
      dist[k] = (scale * sum) >> (31 - 15);
      sum += count[k];
    }
    cycle = (5 * cycle) >> 2;
    const uint32_t max_cycle = (n + 6) << 3;
    if (cycle > max_cycle) cycle = max_cycle;
    until = cycle;
  }
};

struct EBit {
  uint32_t c0 = 1, c = 2, p0 = 1u << 12, cycle = 4, until = 4;
  void reset() { *this = EBit(); }
  void update() {
    if ((c += cycle) > (1u << 13)) {
      c = (c + 1) >> 1;
      c0 = (c0 + 1) >> 1;
      if (c0 == c) ++c;
    }
    p0 = (c0 * (0x80000000u / c)) >> (31 - 13);
    cycle = (5 * cycle) >> 2;
    if (cycle > 64) cycle = 64;
    until = cycle;
  }
};

struct Enc {
  std::vector<uint8_t> out;
  uint32_t base = 0, length = kMax;
  void init() {
    out.clear();
    base = 0;
    length = kMax;
  }
  void carry() {
    size_t i = out.size();
    while (i > 0) {
      --i;
      if (out[i] == 0xFF) {
        out[i] = 0;
      } else {
        ++out[i];
        return;
      }
    }
  }
  void renorm() {
    do {
      out.push_back(uint8_t(base >> 24));
      base <<= 8;
    } while ((length <<= 8) < kMin);
  }
  void bit(EBit& m, uint32_t sym) {
    const uint32_t x = m.p0 * (length >> 13);
    if (sym == 0) {
      length = x;
      ++m.c0;
    } else {
      const uint32_t b = base;
      base += x;
      length -= x;
      if (b > base) carry();
    }
    if (length < kMin) renorm();
    if (--m.until == 0) m.update();
  }
  void symbol(EModel& m, uint32_t sym) {
    if (sym >= m.n) throw Error("laz_write: symbol out of range");
    const uint32_t b = base;
    uint32_t x;
    if (sym == m.n - 1) {
      x = m.dist[sym] * (length >> 15);
      base += x;
      length -= x;
    } else {
      x = m.dist[sym] * (length >>= 15);
      base += x;
      length = m.dist[sym + 1] * length - x;
    }
    if (b > base) carry();
    if (length < kMin) renorm();
    ++m.count[sym];
    if (--m.until == 0) m.update();
  }
  void shortv(uint32_t sym) {
    const uint32_t b = base;
    base += sym * (length >>= 16);
    if (b > base) carry();
    if (length < kMin) renorm();
  }
  void bits(uint32_t nbits, uint32_t sym) {
    if (nbits > 19) {
      shortv(sym & 0xFFFF);
      sym >>= 16;
      nbits -= 16;
    }
    const uint32_t b = base;
    base += sym * (length >>= nbits);
    if (b > base) carry();
    if (length < kMin) renorm();
  }
  void intv(uint32_t sym) {
    shortv(sym & 0xFFFF);
    shortv(sym >> 16);
  }
  void done() {
    const uint32_t b = base;
    bool another = true;
    if (length > 2 * kMin) {
      base += kMin;
      length = kMin >> 1;
    } else {
      base += kMin >> 1;
      length = kMin >> 9;
      another = false;
    }
    if (b > base) carry();
    renorm();
    out.push_back(0);
    out.push_back(0);
    if (another) out.push_back(0);
  }
};

struct IntEnc {
  uint32_t corr_bits = 32, corr_range = 0, bits_high = 8, k = 0;
  int32_t corr_min = INT32_MIN, corr_max = INT32_MAX;
  std::vector<EModel> mb, mc;
  EBit c0;
  void setup(uint32_t bits, uint32_t contexts) {
    if (bits && bits < 32) {
      corr_bits = bits;
      corr_range = 1u << bits;
      corr_min = -int32_t(corr_range / 2);
      corr_max = corr_min + int32_t(corr_range) - 1;
    }
    mb.assign(contexts, EModel());
    for (auto& m : mb) m.create(corr_bits + 1);
    mc.assign(corr_bits + 1, EModel());
    for (uint32_t i = 1; i <= corr_bits; ++i) mc[i].create(i <= bits_high ? 1u << i : 1u << bits_high);
  }
  void reset() {
    for (auto& m : mb) m.reset();
    c0.reset();
    for (uint32_t i = 1; i <= corr_bits; ++i) mc[i].reset();
  }
  void compress(Enc& e, int32_t pred, int32_t real, uint32_t context) {
    int32_t corr = int32_t(uint32_t(real) - uint32_t(pred));
    if (corr_range) {
      if (corr < corr_min)
        corr += int32_t(corr_range);
      else if (corr > corr_max)
        corr -= int32_t(corr_range);
    }
    // interval [-(2^k - 1), 2^k] holding corr
    uint32_t c1 = corr <= 0 ? uint32_t(0) - uint32_t(corr) : uint32_t(corr) - 1;
    k = 0;
    while (c1) {
      c1 >>= 1;
      ++k;
    }
    e.symbol(mb[context], k);
    if (k) {
      uint32_t c = uint32_t(corr);
      if (corr < 0)
        c += uint32_t((uint64_t(1) << k) - 1);
      else
        c -= 1;
      if (k <= bits_high) {
        e.symbol(mc[k], c);
      } else {
        const uint32_t k1 = k - bits_high;
        const uint32_t lo = c & ((1u << k1) - 1);
        e.symbol(mc[k], c >> k1);
        e.bits(k1, lo);
      }
    } else {
      e.bit(c0, uint32_t(corr));
    }
  }
};

struct Med5 {
  int32_t v[5] = {0, 0, 0, 0, 0};
  bool high = true;
  void init() { *this = Med5(); }
  void add(int32_t x) {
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
  int32_t get() const { return v[2]; }
};

const uint8_t kMap[8][8] = {{15, 14, 13, 12, 11, 10, 9, 8}, {14, 0, 1, 3, 6, 10, 10, 9},   {13, 1, 2, 4, 7, 11, 11, 10},
                            {12, 3, 4, 5, 8, 12, 12, 11},   {11, 6, 7, 8, 9, 13, 13, 12},  {10, 10, 11, 12, 13, 14, 14, 13},
                            {9, 10, 11, 12, 13, 14, 15, 14}, {8, 9, 10, 11, 12, 13, 14, 15}};
uint32_t level8(uint32_t n, uint32_t r) { return n > r ? n - r : r - n; }  // |n - r| for 3-bit values
uint32_t level16(uint32_t n, uint32_t r) {
  const uint32_t d = n > r ? n - r : r - n;
  return d > 7 ? 7 : d;
}
// number_return_map_6ctx, [LZ §6]
const uint8_t kMap6[16][16] = {
    {0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5}, {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
    {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3}, {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
    {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};

uint8_t fold(int32_t n) { return uint8_t(n < 0 ? n + 256 : (n > 255 ? n - 256 : n)); }
int32_t clampu8(int32_t n) { return n <= 0 ? 0 : (n >= 255 ? 255 : n); }
uint16_t g16(const uint8_t* p) { uint16_t v; std::memcpy(&v, p, 2); return v; }
uint32_t g32(const uint8_t* p) { uint32_t v; std::memcpy(&v, p, 4); return v; }
uint64_t g64(const uint8_t* p) { uint64_t v; std::memcpy(&v, p, 8); return v; }
void p16(std::vector<uint8_t>& o, uint16_t v) { o.insert(o.end(), (uint8_t*)&v, (uint8_t*)&v + 2); }
void p32(std::vector<uint8_t>& o, uint32_t v) { o.insert(o.end(), (uint8_t*)&v, (uint8_t*)&v + 4); }
void p64(std::vector<uint8_t>& o, uint64_t v) { o.insert(o.end(), (uint8_t*)&v, (uint8_t*)&v + 8); }
void pd(std::vector<uint8_t>& o, double v) { o.insert(o.end(), (uint8_t*)&v, (uint8_t*)&v + 8); }

EModel& lazy(std::unique_ptr<EModel>& m, uint32_t n, std::vector<EModel*>& live) {
  if (!m) {
    m.reset(new EModel());
    m->create(n);
  }
  if (!m->live) {
    m->reset();
    m->live = true;
    live.push_back(m.get());
  }
  return *m;
}

int32_t quantize(float f) {
  if (f > 1e9f) f = 1e9f;
  if (f < -1e9f) f = -1e9f;
  return f >= 0 ? int32_t(f + 0.5f) : int32_t(f - 0.5f);
}

/// GPS time coding shared by GPSTIME11 v2 (v3 = false) and POINT14 v3 ([LZ §5.2], [LZ §6.1]).
struct GpsEnc {
  bool v3 = false;
  uint32_t last = 0, next = 0;
  int64_t lg[4];
  int32_t ld[4], ex[4];
  EModel multi, zero;
  IntEnc ic;
  void setup(bool version3) {
    v3 = version3;
    multi.create(v3 ? 515 : 516);
    zero.create(v3 ? 5 : 6);
    ic.setup(32, 9);
  }
  void init(uint64_t first) {
    last = next = 0;
    for (int i = 0; i < 4; ++i) lg[i] = 0, ld[i] = 0, ex[i] = 0;
    lg[0] = int64_t(first);
    multi.reset();
    zero.reset();
    ic.reset();
  }
  void write(Enc& e, uint64_t bits) {
    const int64_t t = int64_t(bits);
    const int32_t unchanged = 511, full = v3 ? 511 : 512;
    if (ld[last] == 0) {
      if (!v3 && t == lg[last]) {
        e.symbol(zero, 0);
        return;
      }
      const int64_t d64 = int64_t(uint64_t(t) - uint64_t(lg[last]));
      const int32_t d = int32_t(d64);
      if (d64 == int64_t(d)) {
        e.symbol(zero, v3 ? 0 : 1);
        ic.compress(e, 0, d, 0);
        ld[last] = d;
        ex[last] = 0;
      } else {
        for (uint32_t i = 1; i < 4; ++i) {
          const int64_t o64 = int64_t(uint64_t(t) - uint64_t(lg[(last + i) & 3]));
          if (o64 == int64_t(int32_t(o64))) {
            e.symbol(zero, v3 ? i + 1 : i + 2);
            last = (last + i) & 3;
            write(e, bits);
            return;
          }
        }
        e.symbol(zero, v3 ? 1 : 2);
        ic.compress(e, int32_t(uint32_t(uint64_t(lg[last]) >> 32)), int32_t(uint32_t(uint64_t(t) >> 32)), 8);
        e.intv(uint32_t(uint64_t(t)));
        next = (next + 1) & 3;
        last = next;
        ld[last] = 0;
        ex[last] = 0;
      }
      lg[last] = t;
    } else {
      if (!v3 && t == lg[last]) {
        e.symbol(multi, unchanged);
        return;
      }
      const int64_t d64 = int64_t(uint64_t(t) - uint64_t(lg[last]));
      const int32_t d = int32_t(d64);
      if (d64 == int64_t(d)) {
        const int32_t m = quantize(float(d) / float(ld[last]));
        const uint32_t l = uint32_t(ld[last]);
        if (m == 1) {
          e.symbol(multi, 1);
          ic.compress(e, ld[last], d, 1);
          ex[last] = 0;
        } else if (m > 0) {
          if (m < 500) {
            e.symbol(multi, uint32_t(m));
            ic.compress(e, int32_t(uint32_t(m) * l), d, m < 10 ? 2 : 3);
          } else {
            e.symbol(multi, 500);
            ic.compress(e, int32_t(500u * l), d, 4);
            if (++ex[last] > 3) ld[last] = d, ex[last] = 0;
          }
        } else if (m < 0) {
          if (m > -10) {
            e.symbol(multi, uint32_t(500 - m));
            ic.compress(e, int32_t(uint32_t(m) * l), d, 5);
          } else {
            e.symbol(multi, 510);
            ic.compress(e, int32_t(uint32_t(-10) * l), d, 6);
            if (++ex[last] > 3) ld[last] = d, ex[last] = 0;
          }
        } else {
          e.symbol(multi, 0);
          ic.compress(e, 0, d, 7);
          if (++ex[last] > 3) ld[last] = d, ex[last] = 0;
        }
      } else {
        for (uint32_t i = 1; i < 4; ++i) {
          const int64_t o64 = int64_t(uint64_t(t) - uint64_t(lg[(last + i) & 3]));
          if (o64 == int64_t(int32_t(o64))) {
            e.symbol(multi, uint32_t(full) + i);
            last = (last + i) & 3;
            write(e, bits);
            return;
          }
        }
        e.symbol(multi, uint32_t(full));
        ic.compress(e, int32_t(uint32_t(uint64_t(lg[last]) >> 32)), int32_t(uint32_t(uint64_t(t) >> 32)), 8);
        e.intv(uint32_t(uint64_t(t)));
        next = (next + 1) & 3;
        last = next;
        ld[last] = 0;
        ex[last] = 0;
      }
      lg[last] = t;
    }
  }
};

struct RgbEnc {
  EModel used, diff[6];
  void create() {
    used.create(128);
    for (auto& m : diff) m.create(256);
  }
  void reset() {
    used.reset();
    for (auto& m : diff) m.reset();
  }
  /// Returns the "which bytes changed" symbol.
  uint32_t write(Enc& e, uint16_t* last, const uint16_t* c) {
    uint32_t sym = ((last[0] & 0xFF) != (c[0] & 0xFF)) << 0;
    sym |= ((last[0] & 0xFF00) != (c[0] & 0xFF00)) << 1;
    sym |= ((last[1] & 0xFF) != (c[1] & 0xFF)) << 2;
    sym |= ((last[1] & 0xFF00) != (c[1] & 0xFF00)) << 3;
    sym |= ((last[2] & 0xFF) != (c[2] & 0xFF)) << 4;
    sym |= ((last[2] & 0xFF00) != (c[2] & 0xFF00)) << 5;
    sym |= (((c[0] & 0xFF) != (c[1] & 0xFF)) || ((c[0] & 0xFF) != (c[2] & 0xFF)) || ((c[0] & 0xFF00) != (c[1] & 0xFF00)) ||
            ((c[0] & 0xFF00) != (c[2] & 0xFF00)))
           << 6;
    e.symbol(used, sym);
    int32_t dl = 0, dh = 0;
    if (sym & 1) {
      dl = int32_t(c[0] & 255) - (last[0] & 255);
      e.symbol(diff[0], fold(dl));
    }
    if (sym & 2) {
      dh = int32_t(c[0] >> 8) - (last[0] >> 8);
      e.symbol(diff[1], fold(dh));
    }
    if (sym & 64) {
      if (sym & 4) e.symbol(diff[2], fold(int32_t(c[1] & 255) - clampu8(dl + (last[1] & 255))));
      if (sym & 16) {
        dl = (dl + int32_t(c[1] & 255) - (last[1] & 255)) / 2;
        e.symbol(diff[4], fold(int32_t(c[2] & 255) - clampu8(dl + (last[2] & 255))));
      }
      if (sym & 8) e.symbol(diff[3], fold(int32_t(c[1] >> 8) - clampu8(dh + (last[1] >> 8))));
      if (sym & 32) {
        dh = (dh + int32_t(c[1] >> 8) - (last[1] >> 8)) / 2;
        e.symbol(diff[5], fold(int32_t(c[2] >> 8) - clampu8(dh + (last[2] >> 8))));
      }
    }
    last[0] = c[0];
    last[1] = c[1];
    last[2] = c[2];
    return sym;
  }
};

// ---- version 2 chunk writer ([LZ §5]) ----
struct V2Writer {
  int fmt;
  uint32_t extra, base_len;
  bool gps, rgb;
  Enc e;
  // POINT10
  uint8_t last[20];
  uint16_t li[16];
  int32_t lh[8];
  Med5 mx[16], my[16];
  EModel changed, scan[2];
  std::unique_ptr<EModel> bit_byte[256], cls[256], user[256];
  std::vector<EModel*> live;
  IntEnc ic_int, ic_psid, ic_dx, ic_dy, ic_z;
  GpsEnc g;
  RgbEnc rgbm;
  uint16_t lrgb[3];
  std::vector<EModel> bm;
  std::vector<uint8_t> lb;

  V2Writer(int format, uint32_t ex, uint32_t base) : fmt(format), extra(ex), base_len(base) {
    gps = fmt == 1 || fmt == 3;
    rgb = fmt == 2 || fmt == 3;
    changed.create(64);
    scan[0].create(256);
    scan[1].create(256);
    ic_int.setup(16, 4);
    ic_psid.setup(16, 1);
    ic_dx.setup(32, 2);
    ic_dy.setup(32, 22);
    ic_z.setup(32, 20);
    g.setup(false);
    rgbm.create();
    bm.assign(extra, EModel());
    for (auto& m : bm) m.create(256);
    lb.assign(extra, 0);
  }
  void init(const uint8_t* rec) {
    e.init();
    for (auto* m : live) m->live = false;
    live.clear();
    for (int i = 0; i < 16; ++i) mx[i].init(), my[i].init(), li[i] = 0, lh[i / 2] = 0;
    changed.reset();
    scan[0].reset();
    scan[1].reset();
    ic_int.reset();
    ic_psid.reset();
    ic_dx.reset();
    ic_dy.reset();
    ic_z.reset();
    std::memcpy(last, rec, 20);
    if (gps) g.init(g64(rec + 20));
    if (rgb) {
      rgbm.reset();
      const uint8_t* c = rec + (gps ? 28 : 20);
      lrgb[0] = g16(c), lrgb[1] = g16(c + 2), lrgb[2] = g16(c + 4);
    }
    for (auto& m : bm) m.reset();
    if (extra) std::memcpy(lb.data(), rec + base_len, extra);
  }
  void write(const uint8_t* it) {
    const uint32_t r = it[14] & 7, n = (it[14] >> 3) & 7;
    const uint32_t m = kMap[n][r], l = level8(n, r);
    const uint16_t intensity = g16(it + 12);
    const uint32_t cv = ((last[14] != it[14]) << 5) | ((li[m] != intensity) << 4) | ((last[15] != it[15]) << 3) |
                        ((last[16] != it[16]) << 2) | ((last[17] != it[17]) << 1) | (g16(last + 18) != g16(it + 18));
    e.symbol(changed, cv);
    if (cv & 32) e.symbol(lazy(bit_byte[last[14]], 256, live), it[14]);
    if (cv & 16) {
      ic_int.compress(e, li[m], intensity, m < 3 ? m : 3);
      li[m] = intensity;
    }
    if (cv & 8) e.symbol(lazy(cls[last[15]], 256, live), it[15]);
    if (cv & 4) e.symbol(scan[(it[14] >> 6) & 1], fold(int32_t(it[16]) - int32_t(last[16])));
    if (cv & 2) e.symbol(lazy(user[last[17]], 256, live), it[17]);
    if (cv & 1) ic_psid.compress(e, g16(last + 18), g16(it + 18), 0);
    int32_t diff = int32_t(g32(it) - g32(last));
    ic_dx.compress(e, mx[m].get(), diff, n == 1);
    mx[m].add(diff);
    uint32_t kb = ic_dx.k;
    diff = int32_t(g32(it + 4) - g32(last + 4));
    ic_dy.compress(e, my[m].get(), diff, (n == 1) + (kb < 20 ? (kb & ~1u) : 20));
    my[m].add(diff);
    kb = (ic_dx.k + ic_dy.k) / 2;
    ic_z.compress(e, lh[l], int32_t(g32(it + 8)), (n == 1) + (kb < 18 ? (kb & ~1u) : 18));
    lh[l] = int32_t(g32(it + 8));
    std::memcpy(last, it, 20);
    if (gps) g.write(e, g64(it + 20));
    if (rgb) {
      const uint8_t* c = it + (gps ? 28 : 20);
      const uint16_t cur[3] = {g16(c), g16(c + 2), g16(c + 4)};
      rgbm.write(e, lrgb, cur);
    }
    for (uint32_t i = 0; i < extra; ++i) {
      e.symbol(bm[i], fold(int32_t(it[base_len + i]) - int32_t(lb[i])));
      lb[i] = it[base_len + i];
    }
  }
  void finish(std::vector<uint8_t>& out) {
    e.done();
    out.insert(out.end(), e.out.begin(), e.out.end());
  }
};

// ---- version 3 chunk writer ([LZ §6]) ----
struct P14 {
  int32_t X, Y, Z;
  uint16_t intensity;
  uint32_t ret, nret, cflags, channel, sdf, eofl, cls, user;
  int16_t scan;
  uint16_t psid;
  uint64_t gps;
  bool gps_change;
};
P14 parse14(const uint8_t* r) {
  P14 p;
  p.X = int32_t(g32(r));
  p.Y = int32_t(g32(r + 4));
  p.Z = int32_t(g32(r + 8));
  p.intensity = g16(r + 12);
  p.ret = r[14] & 15;
  p.nret = r[14] >> 4;
  p.cflags = r[15] & 15;
  p.channel = (r[15] >> 4) & 3;
  p.sdf = (r[15] >> 6) & 1;
  p.eofl = r[15] >> 7;
  p.cls = r[16];
  p.user = r[17];
  p.scan = int16_t(g16(r + 18));
  p.psid = g16(r + 20);
  p.gps = g64(r + 22);
  p.gps_change = false;
  return p;
}
double asDouble(uint64_t b) {
  double d;
  std::memcpy(&d, &b, 8);
  return d;
}

struct Ctx14 {
  bool unused = true, created = false;
  P14 last;
  uint16_t li[8];
  Med5 mx[12], my[12];
  int32_t lz[8];
  EModel changed[8], channel, rn_same;
  std::unique_ptr<EModel> nret[16], rn[16], cls[64], flags[64], user[64];
  IntEnc dX, dY, Z, inten, scan, psid;
  GpsEnc g;
  // RGB / NIR / bytes for this context
  uint16_t lrgb[4];
  RgbEnc rgbm;
  EModel nir_used, nir[2];
  std::vector<EModel> bm;
  std::vector<uint8_t> lb;
  bool rgb_unused = true, bytes_unused = true;
};

struct V3Writer {
  int fmt;
  uint32_t extra, base_len;
  bool rgb, nir;
  Enc layers[9];
  bool changed[9];
  Enc e_rgb, e_nir;
  bool ch_rgb = false, ch_nir = false;
  std::vector<Enc> e_bytes;
  std::vector<uint8_t> ch_bytes;
  Ctx14 ctx[4];
  std::vector<EModel*> live;
  uint32_t cur = 0, rgb_cur = 0, bytes_cur = 0;
  uint32_t count = 0;

  V3Writer(int format, uint32_t ex, uint32_t base) : fmt(format), extra(ex), base_len(base) {
    rgb = fmt == 7 || fmt == 8;
    nir = fmt == 8;
    e_bytes.assign(extra, Enc());
    ch_bytes.assign(extra, 0);
  }
  void initCtx(uint32_t c, const P14& item, const uint16_t* crgb, const uint8_t* cbytes) {
    Ctx14& x = ctx[c];
    if (!x.created) {
      for (auto& m : x.changed) m.create(128);
      x.channel.create(3);
      x.rn_same.create(13);
      x.dX.setup(32, 2);
      x.dY.setup(32, 22);
      x.Z.setup(32, 20);
      x.inten.setup(16, 4);
      x.scan.setup(16, 2);
      x.psid.setup(16, 1);
      x.g.setup(true);
      x.rgbm.create();
      x.nir_used.create(4);
      x.nir[0].create(256);
      x.nir[1].create(256);
      x.bm.assign(extra, EModel());
      for (auto& m : x.bm) m.create(256);
      x.lb.assign(extra, 0);
      x.created = true;
    }
    for (auto& m : x.changed) m.reset();
    x.channel.reset();
    x.rn_same.reset();
    x.dX.reset();
    x.dY.reset();
    x.Z.reset();
    x.inten.reset();
    x.scan.reset();
    x.psid.reset();
    for (int i = 0; i < 12; ++i) x.mx[i].init(), x.my[i].init();
    for (int i = 0; i < 8; ++i) x.lz[i] = item.Z, x.li[i] = item.intensity;
    x.g.init(item.gps);
    x.last = item;
    x.last.gps_change = false;
    if (crgb) initRgb(c, crgb);
    if (cbytes) initBytes(c, cbytes);
    // lazily created models start afresh in every context initialisation
    for (auto& m : x.nret) if (m) m->live = false;
    for (auto& m : x.rn) if (m) m->live = false;
    for (auto& m : x.cls) if (m) m->live = false;
    for (auto& m : x.flags) if (m) m->live = false;
    for (auto& m : x.user) if (m) m->live = false;
    x.unused = false;
  }
  void initRgb(uint32_t c, const uint16_t* crgb) {
    Ctx14& x = ctx[c];
    x.rgbm.reset();
    x.nir_used.reset();
    x.nir[0].reset();
    x.nir[1].reset();
    std::memcpy(x.lrgb, crgb, 8);
    x.rgb_unused = false;
  }
  void initBytes(uint32_t c, const uint8_t* cbytes) {
    Ctx14& x = ctx[c];
    for (auto& m : x.bm) m.reset();
    if (extra) std::memcpy(x.lb.data(), cbytes, extra);
    x.bytes_unused = false;
  }
  void rgbOf(const uint8_t* rec, uint16_t* c) const {
    c[0] = c[1] = c[2] = c[3] = 0;
    if (rgb) c[0] = g16(rec + 30), c[1] = g16(rec + 32), c[2] = g16(rec + 34);
    if (nir) c[3] = g16(rec + 36);
  }
  void init(const uint8_t* rec) {
    for (auto& l : layers) l.init();
    for (auto& c : changed) c = false;
    e_rgb.init();
    e_nir.init();
    ch_rgb = ch_nir = false;
    for (auto& b : e_bytes) b.init();
    std::fill(ch_bytes.begin(), ch_bytes.end(), 0);
    for (auto& c : ctx) c.unused = c.rgb_unused = c.bytes_unused = true;
    const P14 p = parse14(rec);
    cur = rgb_cur = bytes_cur = p.channel;
    uint16_t c[4];
    rgbOf(rec, c);
    initCtx(cur, p, c, rec + base_len);
    count = 1;
  }
  void write(const uint8_t* rec) {
    ++count;
    const P14 it = parse14(rec);
    P14* last = &ctx[cur].last;
    const uint32_t lpr = (last->ret == 1 ? 1 : 0) + (last->ret >= last->nret ? 2 : 0) + (last->gps_change ? 4 : 0);
    const uint32_t sc = it.channel;
    if (sc != cur && !ctx[sc].unused) last = &ctx[sc].last;
    const bool psc = it.psid != last->psid;
    const bool gtc = asDouble(it.gps) != asDouble(last->gps);
    const bool sac = it.scan != last->scan;
    const uint32_t last_n = last->nret, last_r = last->ret, n = it.nret, r = it.ret;
    uint32_t cv = ((sc != cur) << 6) | (psc << 5) | (gtc << 4) | (sac << 3) | ((n != last_n) << 2);
    if (r != last_r) {
      if (r == (last_r + 1) % 16)
        cv |= 1;
      else if (r == (last_r + 15) % 16)
        cv |= 2;
      else
        cv |= 3;
    }
    Enc& xy = layers[0];
    xy.symbol(ctx[cur].changed[lpr], cv);
    if (cv & 64) {
      const int32_t diff = int32_t(sc) - int32_t(cur);
      xy.symbol(ctx[cur].channel, uint32_t(diff > 0 ? diff - 1 : diff + 4 - 1));
      if (ctx[sc].unused) {
        const P14 copy = ctx[cur].last;
        initCtx(sc, copy, nullptr, nullptr);
        last = &ctx[sc].last;
      }
      cur = sc;
    }
    Ctx14& x = ctx[cur];
    if (cv & 4) xy.symbol(lazy(x.nret[last_n], 16, live), n);
    if ((cv & 3) == 3) {
      if (gtc) {
        xy.symbol(lazy(x.rn[last_r], 16, live), r);
      } else {
        const int32_t diff = int32_t(r) - int32_t(last_r);
        xy.symbol(x.rn_same, uint32_t(diff > 1 ? diff - 2 : diff + 16 - 2));
      }
    }
    const uint32_t m = kMap6[n][r], l = level16(n, r);
    const uint32_t cpr = (r == 1 ? 1 : 0) + (r >= n ? 2 : 0);
    const uint32_t mi = (m << 1) | (gtc ? 1 : 0);
    int32_t diff = int32_t(uint32_t(it.X) - uint32_t(last->X));
    x.dX.compress(xy, x.mx[mi].get(), diff, n == 1);
    x.mx[mi].add(diff);
    uint32_t kb = x.dX.k;
    diff = int32_t(uint32_t(it.Y) - uint32_t(last->Y));
    x.dY.compress(xy, x.my[mi].get(), diff, (n == 1) + (kb < 20 ? (kb & ~1u) : 20));
    x.my[mi].add(diff);
    kb = (x.dX.k + x.dY.k) / 2;
    x.Z.compress(layers[1], x.lz[l], it.Z, (n == 1) + (kb < 18 ? (kb & ~1u) : 18));
    x.lz[l] = it.Z;
    changed[1] = true;
    if (it.cls != last->cls) changed[2] = true;
    layers[2].symbol(lazy(x.cls[((last->cls & 0x1F) << 1) + (cpr == 3 ? 1 : 0)], 256, live), it.cls);
    const uint32_t lf = (last->eofl << 5) | (last->sdf << 4) | last->cflags;
    const uint32_t f = (it.eofl << 5) | (it.sdf << 4) | it.cflags;
    if (f != lf) changed[3] = true;
    layers[3].symbol(lazy(x.flags[lf], 64, live), f);
    if (it.intensity != last->intensity) changed[4] = true;
    const uint32_t ii = (cpr << 1) | (gtc ? 1 : 0);
    x.inten.compress(layers[4], x.li[ii], it.intensity, cpr);
    x.li[ii] = it.intensity;
    if (sac) {
      changed[5] = true;
      x.scan.compress(layers[5], last->scan, it.scan, gtc);
    }
    if (it.user != last->user) changed[6] = true;
    layers[6].symbol(lazy(x.user[last->user / 4], 256, live), it.user);
    if (psc) {
      changed[7] = true;
      x.psid.compress(layers[7], last->psid, it.psid, 0);
    }
    if (gtc) {
      changed[8] = true;
      x.g.write(layers[8], it.gps);
    }
    *last = it;
    last->gps_change = gtc;
    // RGB14 / RGBNIR14
    // RGB14 / RGBNIR14 / BYTE14 follow the POINT14 channel; on a switch to a channel already
    // seen in this chunk LASzip keeps predicting from the previous channel's last values
    if (rgb) {
      uint16_t* lc = ctx[rgb_cur].lrgb;
      if (cur != rgb_cur) {
        rgb_cur = cur;
        if (ctx[rgb_cur].rgb_unused) {
          uint16_t copy[4];
          std::memcpy(copy, lc, 8);
          initRgb(rgb_cur, copy);
          lc = ctx[rgb_cur].lrgb;
        }
      }
      Ctx14& y = ctx[rgb_cur];
      uint16_t c[4];
      rgbOf(rec, c);
      if (y.rgbm.write(e_rgb, lc, c)) ch_rgb = true;
      if (nir) {
        const uint32_t sym = ((lc[3] & 0xFF) != (c[3] & 0xFF)) | (((lc[3] & 0xFF00) != (c[3] & 0xFF00)) << 1);
        e_nir.symbol(y.nir_used, sym);
        if (sym & 1) e_nir.symbol(y.nir[0], fold(int32_t(c[3] & 255) - (lc[3] & 255)));
        if (sym & 2) e_nir.symbol(y.nir[1], fold(int32_t(c[3] >> 8) - (lc[3] >> 8)));
        if (sym) ch_nir = true;
        lc[3] = c[3];
      }
    }
    if (extra) {
      uint8_t* lb = ctx[bytes_cur].lb.data();
      if (cur != bytes_cur) {
        bytes_cur = cur;
        if (ctx[bytes_cur].bytes_unused) {
          std::vector<uint8_t> copy(lb, lb + extra);
          initBytes(bytes_cur, copy.data());
          lb = ctx[bytes_cur].lb.data();
        }
      }
      Ctx14& y = ctx[bytes_cur];
      for (uint32_t i = 0; i < extra; ++i) {
        const int32_t d = int32_t(rec[base_len + i]) - int32_t(lb[i]);
        if (d) ch_bytes[i] = 1;
        e_bytes[i].symbol(y.bm[i], fold(d));
        lb[i] = rec[base_len + i];
      }
    }
  }
  void finish(std::vector<uint8_t>& out) {
    for (auto* m : live) m->live = false;
    live.clear();
    p32(out, count);
    changed[0] = true;
    std::vector<Enc*> all;
    std::vector<bool> use;
    for (int i = 0; i < 9; ++i) all.push_back(&layers[i]), use.push_back(changed[i]);
    if (rgb) all.push_back(&e_rgb), use.push_back(ch_rgb);
    if (nir) all.push_back(&e_nir), use.push_back(ch_nir);
    for (uint32_t i = 0; i < extra; ++i) all.push_back(&e_bytes[i]), use.push_back(ch_bytes[i] != 0);
    for (size_t i = 0; i < all.size(); ++i) {
      if (use[i]) all[i]->done();
      p32(out, use[i] ? uint32_t(all[i]->out.size()) : 0u);
    }
    for (size_t i = 0; i < all.size(); ++i)
      if (use[i]) out.insert(out.end(), all[i]->out.begin(), all[i]->out.end());
  }
};

}  // namespace

void writeLazPoints(const std::string& path, const LazWriteSpec& spec, const uint8_t* records, size_t count) {
  const int fmt = spec.point_format;
  const bool f14 = fmt >= 6;
  uint32_t base = f14 ? 30 : 20;
  if (fmt == 1 || fmt == 3) base += 8;
  if (fmt == 2 || fmt == 3 || fmt == 7) base += 6;
  if (fmt == 8) base += 8;
  if (!((fmt >= 0 && fmt <= 3) || (fmt >= 6 && fmt <= 8))) throw Error("writeLazPoints: unsupported format");
  if (spec.record_length < base) throw Error("writeLazPoints: record length too short");
  const uint32_t extra = spec.record_length - base;
  const bool v14 = spec.las_minor >= 4;
  if (f14 && !v14) throw Error("writeLazPoints: formats 6-8 need LAS 1.4");
  const uint16_t header_size = v14 ? 375 : 227;
  const uint16_t compressor = f14 ? 3 : 2;
  const bool variable = spec.chunk_size == 0xFFFFFFFFu;
  // items
  std::vector<uint16_t> items;  // type, size, version triples
  auto item = [&](uint16_t t, uint16_t s, uint16_t v) { items.push_back(t), items.push_back(s), items.push_back(v); };
  if (!f14) {
    item(6, 20, 2);
    if (fmt == 1 || fmt == 3) item(7, 8, 2);
    if (fmt == 2 || fmt == 3) item(8, 6, 2);
    if (extra) item(0, uint16_t(extra), 2);
  } else {
    item(10, 30, 3);
    if (fmt == 7) item(11, 6, 3);
    if (fmt == 8) item(12, 8, 3);
    if (extra) item(14, uint16_t(extra), 3);
  }
  const uint16_t nitems = uint16_t(items.size() / 3);
  const uint16_t vlr_len = uint16_t(34 + 6 * nitems);
  const uint32_t offset_to_points = header_size + 54 + vlr_len;

  // bounds and return counts
  double mn[3] = {1e300, 1e300, 1e300}, mx[3] = {-1e300, -1e300, -1e300};
  uint64_t by_return[15] = {0};
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* r = records + i * spec.record_length;
    for (int a = 0; a < 3; ++a) {
      const double v = int32_t(g32(r + 4 * a)) * spec.scale[a] + spec.offset[a];
      mn[a] = std::min(mn[a], v);
      mx[a] = std::max(mx[a], v);
    }
    const uint32_t rn = f14 ? (r[14] & 15) : (r[14] & 7);
    if (rn >= 1 && rn <= 15) ++by_return[rn - 1];
  }
  if (!count) mn[0] = mn[1] = mn[2] = mx[0] = mx[1] = mx[2] = 0;

  std::vector<uint8_t> out;
  out.insert(out.end(), {'L', 'A', 'S', 'F'});
  p16(out, 0);                     // file source id
  p16(out, f14 ? 0x10 : 0);        // global encoding (WKT bit for 1.4 formats 6+)
  out.insert(out.end(), 16, 0);    // GUID
  out.push_back(1);
  out.push_back(uint8_t(spec.las_minor));
  {
    char sys[32] = "terramap", sw[32] = "terramap laz_write";
    out.insert(out.end(), sys, sys + 32);
    out.insert(out.end(), sw, sw + 32);
  }
  p16(out, 1);
  p16(out, 2024);
  p16(out, header_size);
  p32(out, offset_to_points);
  p32(out, 1);  // VLRs
  out.push_back(uint8_t(fmt | 0x80));
  p16(out, spec.record_length);
  const bool legacy_ok = !f14 && count <= 0xFFFFFFFFu;
  p32(out, legacy_ok ? uint32_t(count) : 0);
  for (int i = 0; i < 5; ++i) p32(out, legacy_ok ? uint32_t(by_return[i]) : 0);
  for (int a = 0; a < 3; ++a) pd(out, spec.scale[a]);
  for (int a = 0; a < 3; ++a) pd(out, spec.offset[a]);
  for (int a = 0; a < 3; ++a) pd(out, mx[a]), pd(out, mn[a]);
  if (v14) {
    p64(out, 0);  // waveform
    p64(out, 0);  // EVLR start
    p32(out, 0);  // EVLR count
    p64(out, count);
    for (int i = 0; i < 15; ++i) p64(out, by_return[i]);
  }
  // LASzip VLR [LZ §1]
  p16(out, 0);
  {
    char uid[16] = "laszip encoded";
    out.insert(out.end(), uid, uid + 16);
  }
  p16(out, 22204);
  p16(out, vlr_len);
  {
    char desc[32] = "terramap laz_write";
    out.insert(out.end(), desc, desc + 32);
  }
  p16(out, compressor);
  p16(out, 0);  // coder
  out.push_back(3);
  out.push_back(4);
  p16(out, 3);
  p32(out, 0);  // options
  p32(out, spec.chunk_size);
  p64(out, uint64_t(-1));
  p64(out, uint64_t(-1));
  p16(out, nitems);
  for (uint16_t v : items) p16(out, v);
  if (out.size() != offset_to_points) throw Error("writeLazPoints: header size mismatch");
  const size_t table_ptr = out.size();
  p64(out, 0);  // chunk table offset, patched below

  std::vector<uint32_t> chunk_counts, chunk_bytes;
  std::unique_ptr<V2Writer> w2;
  std::unique_ptr<V3Writer> w3;
  if (f14)
    w3.reset(new V3Writer(fmt, extra, base));
  else
    w2.reset(new V2Writer(fmt, extra, base));
  size_t i = 0, ci = 0;
  while (i < count) {
    uint64_t n = variable ? (spec.chunk_points.empty() ? 50000 : spec.chunk_points[ci % spec.chunk_points.size()])
                          : spec.chunk_size;
    if (n == 0) n = 1;
    n = std::min<uint64_t>(n, count - i);
    const size_t start = out.size();
    const uint8_t* rec = records + i * spec.record_length;
    out.insert(out.end(), rec, rec + spec.record_length);  // raw first point [LZ §2]
    if (w2) {
      w2->init(rec);
      for (uint64_t j = 1; j < n; ++j) w2->write(rec + j * spec.record_length);
      w2->finish(out);
    } else {
      w3->init(rec);
      for (uint64_t j = 1; j < n; ++j) w3->write(rec + j * spec.record_length);
      w3->finish(out);
    }
    chunk_counts.push_back(uint32_t(n));
    chunk_bytes.push_back(uint32_t(out.size() - start));
    i += n;
    ++ci;
  }
  // chunk table [LZ §3]
  const uint64_t table_pos = out.size();
  std::memcpy(&out[table_ptr], &table_pos, 8);
  p32(out, 0);
  p32(out, uint32_t(chunk_counts.size()));
  if (!chunk_counts.empty()) {
    Enc e;
    e.init();
    IntEnc ic;
    ic.setup(32, 2);
    ic.reset();
    for (size_t c = 0; c < chunk_counts.size(); ++c) {
      if (variable) ic.compress(e, c ? int32_t(chunk_counts[c - 1]) : 0, int32_t(chunk_counts[c]), 0);
      ic.compress(e, c ? int32_t(chunk_bytes[c - 1]) : 0, int32_t(chunk_bytes[c]), 1);
    }
    e.done();
    out.insert(out.end(), e.out.begin(), e.out.end());
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw FileError(path, "cannot create");
  const bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size();
  if (std::fclose(f) != 0 || !ok) throw FileError(path, "write error");
}

}  // namespace terramap::io::detail

#ifdef TERRAMAP_LAZ_WRITE_MAIN
#include <iostream>
#include <iterator>
#include <string>
int main(int argc, char** argv) {
  using namespace terramap::io::detail;
  if (argc != 9) {
    std::fprintf(stderr, "usage: laz-write OUT.laz FORMAT RECORD_LENGTH LAS_MINOR fixed:N|var:N1,N2 OFFX OFFY OFFZ < records\n");
    return 2;
  }
  try {
    LazWriteSpec s;
    s.point_format = std::stoi(argv[2]);
    s.record_length = uint16_t(std::stoi(argv[3]));
    s.las_minor = std::stoi(argv[4]);
    const std::string cs = argv[5];
    if (cs.rfind("fixed:", 0) == 0) {
      s.chunk_size = uint32_t(std::stoul(cs.substr(6)));
    } else if (cs.rfind("var:", 0) == 0) {
      s.chunk_size = 0xFFFFFFFFu;
      size_t p = 4;
      while (p < cs.size()) {
        size_t q = cs.find(',', p);
        if (q == std::string::npos) q = cs.size();
        s.chunk_points.push_back(uint32_t(std::stoul(cs.substr(p, q - p))));
        p = q + 1;
      }
    } else {
      throw std::runtime_error("bad chunk spec " + cs);
    }
    for (int a = 0; a < 3; ++a) s.offset[a] = std::stod(argv[6 + a]);
    std::vector<uint8_t> rec((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
    if (rec.size() % s.record_length) throw std::runtime_error("input is not a whole number of records");
    writeLazPoints(argv[1], s, rec.data(), rec.size() / s.record_length);
  } catch (std::exception& e) {
    std::fprintf(stderr, "laz-write: %s\n", e.what());
    return 1;
  }
  return 0;
}
#endif
