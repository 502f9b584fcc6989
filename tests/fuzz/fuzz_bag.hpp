#pragma once
// What the bag harnesses check of any io::Bag that opened: every message read in time order and
// as many as its index holds, then one topic alone, its first message skipped, the rest of that
// topic and of its ranks only.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "terramap/io/bag.hpp"

namespace terramap::fuzz {

inline void readWholeBag(io::Bag& bag) {
  io::BagMessage m;
  size_t n = 0;
  uint64_t last = 0;
  while (bag.next(m)) {
    expect(m.stamp_ns >= last, "messages out of time order");
    last = m.stamp_ns;
    ++n;
  }
  expect(n == bag.summary().messages, "fewer messages read than the index holds");
  if (bag.summary().connections.empty()) return;
  const std::string topic = bag.summary().connections[0].topic;
  bag.select({topic});
  size_t k = bag.skip(1);
  while (bag.next(m)) expect(m.topic == topic && m.index == k++, "a message of another topic or rank");
  expect(k == bag.messageCount(topic), "the topic's count differs from its messages");
}

}  // namespace terramap::fuzz
