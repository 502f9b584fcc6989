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
    if (!s.default_text.empty()) {  // a described default ("" = the struct's, none shown) is the struct's
      EXPECT_EQ(parseSettingFlag(s, s.default_text), s.get(def)) << s.key << " default " << s.default_text;
    }
    // Another value the table takes and validate() takes with the other defaults (a setting may be
    // bounded by another, as a stride by its patch): the first of a few candidates near the low end
    // of the range, a quarter and half into it, or near the value without a range.
    const double lo = s.range.lo, hi = s.range.hi;
    const SettingValue current = s.get(def);
    std::vector<SettingValue> candidates;
    if (auto* b = std::get_if<bool>(&current)) candidates.push_back(!*b);
    else if (auto* c = std::get_if<std::string>(&current))
      for (const std::string& n : s.choices) candidates.push_back(n);
    else if (auto* names = std::get_if<std::vector<std::string>>(&current)) {
      if (names->size() > 1) candidates.push_back(std::vector<std::string>(names->begin(), names->end() - 1));
      for (const std::string& n : s.choices) candidates.push_back(std::vector<std::string>{n});
    }
    else {
      std::vector<double> near;
      const double base = std::isfinite(lo) ? lo : 0.0;
      for (double step : {1.0, 2.0, 4.0, 8.0, 16.0, 64.0}) near.push_back(base + (std::get_if<int64_t>(&current) ? step : step / 8));
      if (std::isfinite(lo) && std::isfinite(hi)) near.insert(near.end(), {lo + (hi - lo) * 0.25, lo + (hi - lo) * 0.5});
      for (double v : near) {
        if (std::get_if<int64_t>(&current)) candidates.push_back(int64_t(std::llround(v)));
        else if (std::get_if<double>(&current)) candidates.push_back(v);
        else if (auto* r = std::get_if<std::vector<double>>(&current)) {
          std::vector<double> list = *r;
          if (s.count > 0) list.back() = v;  // a fixed count: another last value
          else list.push_back(v > 0 ? v : 1.0);
          candidates.push_back(list);
        }
      }
    }
    P p = def;
    bool found = false;
    SettingValue other;
    for (const SettingValue& c : candidates) {
      if (c == current) continue;
      try {
        checkSetting(s, c);
        P q = def;
        s.set(q, c);
        q.validate();
      } catch (const Error&) {
        continue;
      }
      other = c;
      found = true;
      break;
    }
    ASSERT_TRUE(found) << s.key << ": no other value in " << s.range.text() << " that validate() takes";
    s.set(p, other);
    EXPECT_EQ(s.get(p), other) << s.key;
    // ... and refuses what it refuses: a value just outside each finite end of the range (one a
    // field of the type can hold).
    for (const bool low : {true, false}) {
      const double end = low ? lo : hi;
      if (!std::isfinite(end) || end >= 4294967295.0 || (s.range.has_off && s.range.off == end + (low ? -1 : 1))) continue;
      P q = def;
      SettingValue out = s.get(q);
      if (auto* i = std::get_if<int64_t>(&out)) *i = int64_t(end) + (low ? -1 : 1);
      else if (auto* d = std::get_if<double>(&out)) *d = (low ? s.range.lo_open : s.range.hi_open) ? end : end + (low ? -0.5 : 0.5);
      else if (auto* r = std::get_if<std::vector<double>>(&out)) {
        // Whole numbers (perhaps an array of integers, whose writer refuses 2.5): a whole step out.
        bool whole = true;
        for (double d : *r) whole = whole && d == std::floor(d);
        const double step = whole ? 1.0 : 0.5;
        const double bad = (low ? s.range.lo_open : s.range.hi_open) ? end : end + (low ? -step : step);
        if (s.count > 0) r->back() = bad;
        else r->push_back(bad);
      } else continue;
      if (std::get_if<int64_t>(&out) && low && std::get<int64_t>(out) < 0 && std::get<int64_t>(s.get(def)) >= 0 &&
          end == 0)
        continue;  // an unsigned field cannot hold -1
      // Refused by validate(), or already by the writer (an array of integers refuses 2.5).
      EXPECT_ANY_THROW({
        s.set(q, out);
        q.validate();
      }) << s.key << " = " << formatSetting(s, out) << " outside " << s.range.text();
    }
    for (const auto& t : table) EXPECT_TRUE(t.key == s.key || t.get(p) == t.get(def)) << s.key << " changed " << t.key;
  }
}

}  // namespace terramap::testing
