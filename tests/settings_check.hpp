#pragma once
// Checks of a settings table bound apart from its description (setting::bound): the described
// default is the struct's, and each setting reaches its own field and no other.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap::testing {

template <class P>
void expectBoundToTheirFields(const Settings<P>& table, const std::vector<SettingInfo>& described, const P& def) {
  ASSERT_EQ(table.size(), described.size());
  for (const auto& s : table) {
    EXPECT_EQ(parseSettingFlag(s, s.default_text), s.get(def)) << s.key << " default " << s.default_text;
    P p = def;
    SettingValue other = s.get(p);
    // Another valid value: a quarter (or half) into the range, or near the value without one.
    const double lo = s.range.lo, hi = s.range.hi;
    const auto pick = [&](double v, double step) {
      if (std::isfinite(lo) && std::isfinite(hi)) {
        const double a = lo + (hi - lo) * 0.25, b = lo + (hi - lo) * 0.5;
        return v == a ? b : a;
      }
      const double base = std::isfinite(lo) ? lo : v;
      return v == base + step ? base + 2 * step : base + step;
    };
    if (auto* b = std::get_if<bool>(&other)) *b = !*b;
    else if (auto* i = std::get_if<int64_t>(&other)) *i = int64_t(std::llround(pick(double(*i), 1)));
    else if (auto* d = std::get_if<double>(&other)) *d = pick(*d, 0.125);
    else if (auto* c = std::get_if<std::string>(&other)) *c = *c == s.choices.front() ? s.choices.back() : s.choices.front();
    else if (auto* r = std::get_if<std::vector<double>>(&other)) r->push_back(r->empty() ? pick(0, 0.125) : r->back() * 2);
    checkSetting(s, other);  // the changed value is a valid one
    s.set(p, other);
    EXPECT_EQ(s.get(p), other) << s.key;
    for (const auto& t : table) EXPECT_TRUE(t.key == s.key || t.get(p) == t.get(def)) << s.key << " changed " << t.key;
  }
}

}  // namespace terramap::testing
