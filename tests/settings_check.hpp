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
    // Another valid value: just above the range's low end (or the value's own, without one).
    const auto base = [&](double v) { return std::isfinite(s.range.lo) ? s.range.lo : v; };
    if (auto* b = std::get_if<bool>(&other)) *b = !*b;
    else if (auto* i = std::get_if<int64_t>(&other)) *i = int64_t(base(double(*i))) + (*i == int64_t(base(double(*i))) + 1 ? 2 : 1);
    else if (auto* d = std::get_if<double>(&other)) *d = base(*d) + (*d == base(*d) + 0.125 ? 0.25 : 0.125);
    else if (auto* c = std::get_if<std::string>(&other)) *c = *c == s.choices.front() ? s.choices.back() : s.choices.front();
    checkSetting(s, other);  // the changed value is a valid one
    s.set(p, other);
    EXPECT_EQ(s.get(p), other) << s.key;
    for (const auto& t : table) EXPECT_TRUE(t.key == s.key || t.get(p) == t.get(def)) << s.key << " changed " << t.key;
  }
}

}  // namespace terramap::testing
